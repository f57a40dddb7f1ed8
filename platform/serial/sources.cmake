# Serial GNSS receivers (termios; no library).
target_sources(berann_platform PRIVATE serial/serial_port.cpp)
