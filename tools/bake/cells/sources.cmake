# Cells: weighed for tile jobs and batches, meshed in batches within the memory budget.
target_sources(berann_bake PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/cell_batches.cpp
)
