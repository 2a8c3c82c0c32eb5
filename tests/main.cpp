// The suite's single main (Catch2 v2): compiled once, linked with every *_test.cpp.
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>
