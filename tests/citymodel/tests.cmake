berann_add_test(berann_citymodel_test
  SOURCES citymodel/city_model_fixtures.cpp citymodel/cityjson_test.cpp
          citymodel/citygml_test.cpp citymodel/real_city_models_test.cpp
          citymodel/srtm_test.cpp citymodel/terrain_grid_test.cpp citymodel/delft_variants.cpp
          citymodel/unseen_city_models_test.cpp
  LIBS berann_bake
  LABELS cpu)
