# LoA stage: G1 building-block cells and G2 coarse cells (Clipper).
target_sources(berann_bake PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/block_cells.cpp
  ${CMAKE_CURRENT_LIST_DIR}/block_pieces.cpp
)
