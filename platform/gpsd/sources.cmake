# gpsd's JSON protocol on its TCP socket (no library: POSIX sockets).
target_sources(berann_platform PRIVATE gpsd/gpsd_client.cpp)
