#pragma once
// Small lattice scenes as TOML text, for the tests of the command line's reports and pictures.
#include <sstream>
#include <string>

namespace grains::test {

// Plane shear in 2D: 10 × 8 disks (d = 1, ρ = 4/π: m = 1) in a box periodic along x of length
// L = 9.8, the disks 0.98 apart along x (each row a compressed periodic chain, overlaps 0.02)
// and touching along y, between a fixed wall at y = 0 and a wall at y = 8 that holds P = 100
// (servo) and slides at V = 2 along x. Imposed: γ̇ = V/H = 2/8 = 0.25, so I = γ̇ √(m/P) = 0.025;
// K_N = 10⁶: κ = K_N/P = 10⁴.
inline std::string plane_shear_scene(double duration) {
    std::ostringstream s;
    s << "dimension = 2\nduration = " << duration << "\noutput_interval = " << duration / 2
      << "\n[law]\nnormal = \"linear\"\nkn = 1.0e6\nfriction = 0.4\nrestitution = 0.1\n"
      << "[md]\nallow_initial_overlap = true\n"
      << "[box]\nlower = [0.0, -1.0]\nupper = [9.8, 10.0]\nperiodic = [true, false]\n"
      << "[[wall]]\npoint = [0.0, 0.0]\nnormal = [0.0, 1.0]\n"
      << "[[wall]]\npoint = [0.0, 8.0]\nnormal = [0.0, -1.0]\nvelocity = [2.0, 0.0]\n"
      << "pressure = 100.0\nservo_gain = 1.0e4\n";
    for (int row = 0; row < 8; ++row) {
        for (int k = 0; k < 10; ++k) {
            s << "[[grain]]\nposition = [" << 0.49 + 0.98 * k << ", " << 0.5 + row
              << "]\ndiameter = 1.0\ndensity = 1.2732395447351628\n";
        }
    }
    return s.str();
}

// A periodic cube of 4 × 4 × 4 spheres (d = 1) 0.98 apart on every axis (L = 3.92): every
// lattice contact overlaps by 0.02 and carries a force.
inline std::string compressed_cube_scene() {
    std::ostringstream s;
    s << "dimension = 3\nduration = 0.002\noutput_interval = 0.001\n"
      << "[law]\nnormal = \"linear\"\nkn = 1.0e5\nfriction = 0.3\nrestitution = 0.5\n"
      << "[md]\nallow_initial_overlap = true\n"
      << "[box]\nlower = [0.0, 0.0, 0.0]\nupper = [3.92, 3.92, 3.92]\n"
      << "periodic = [true, true, true]\n";
    for (int i = 0; i < 4; ++i) {
        for (int j = 0; j < 4; ++j) {
            for (int k = 0; k < 4; ++k) {
                s << "[[grain]]\nposition = [" << 0.49 + 0.98 * i << ", " << 0.49 + 0.98 * j << ", "
                  << 0.49 + 0.98 * k << "]\ndiameter = 1.0\ndensity = 1.0\n";
            }
        }
    }
    return s.str();
}

} // namespace grains::test
