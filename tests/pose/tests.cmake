berann_add_test(berann_pose_test
  SOURCES pose/pose_filter_test.cpp pose/route_matcher_test.cpp pose/drive_replay_test.cpp
          pose/pose_session_test.cpp pose/layering_test.cpp
  LIBS berann_runtime berann_sim
  LABELS cpu)
