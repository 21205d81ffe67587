// EXPECT_CONTAINS(text, part): that `part` occurs in `text`, printing the text
// when it does not. One definition for every test program.
#pragma once

#include <string>

#include <gtest/gtest.h>

#define EXPECT_CONTAINS(text, part) \
  EXPECT_NE(std::string(text).find(part), std::string::npos) << "in: " << (text)
