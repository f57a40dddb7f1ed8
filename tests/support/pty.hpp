// A pty pair that stands in for a GNSS receiver's tty: the slave is the device a SerialPort
// opens, the master is the receiver's side (write sentences, close it to unplug).
#pragma once

#include <pty.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <string>

namespace berann::test {

struct Pty {
  int master = -1, slave = -1;
  std::string name;
  Pty() {
    char buf[128];
    EXPECT_EQ(::openpty(&master, &slave, buf, nullptr, nullptr), 0);
    name = buf;
  }
  ~Pty() {
    if (master >= 0) ::close(master);
    if (slave >= 0) ::close(slave);
  }
  Pty(const Pty&) = delete;
  Pty& operator=(const Pty&) = delete;
};

}  // namespace berann::test
