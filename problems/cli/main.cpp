#include <cstdio>
int main() { std::puts("grains " GRAINS_VERSION); return 0; }
