# Tile jobs: plan, job and merge (bake_jobs.hpp), what the batch engines' runners call.
target_sources(berann_bake PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/bake_jobs.cpp
  ${CMAKE_CURRENT_LIST_DIR}/bake_plan.cpp
  ${CMAKE_CURRENT_LIST_DIR}/plan_folder.cpp
  ${CMAKE_CURRENT_LIST_DIR}/plan_strips.cpp
  ${CMAKE_CURRENT_LIST_DIR}/plan_table.cpp
)
