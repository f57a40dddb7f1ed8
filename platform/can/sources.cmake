# SocketCAN raw sockets (Linux kernel headers only; no library).
target_sources(berann_platform PRIVATE can/socketcan_source.cpp)
