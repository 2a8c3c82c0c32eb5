#pragma once
// `grains picture RUN.h5 [--frame K] --out FILE.png|FILE.svg [--colour C] [--slab AXIS:LOW:HIGH]`:
// the force-chain picture of one frame (the seed's Figure 2, Radjai's pictures): a segment
// between the centres of each contact's grains, across periodic images (the branch vector
// x_j + s ⊙ L − x_i, docs/output.md), from the centre to the contact point for a wall, its
// width proportional to the normal force |f·n| (the mean 0.15 mean diameters wide), over the
// grains drawn as circles coloured by speed, spin, coordination or nothing. 3D runs: the grains
// of a slab, projected on the two other axes. Drawn by problems/cli/force_chains.py (embedded in
// the program) with matplotlib, under /usr/bin/python3 by default.
#include <filesystem>
#include <ostream>
#include <string>

namespace grains {

struct PictureCommand {
    std::filesystem::path run;
    long frame = -1; // negative: from the end (−1 the last frame)
    std::filesystem::path output;
    std::string colour = "speed"; // speed | spin | coordination | none
    std::string slab;             // 3D: AXIS:LOW:HIGH; empty: central, two mean diameters thick
    std::string python = "/usr/bin/python3";
};

// The frame of the run the command draws, once the request is checked: the run file opens, the
// frame is in range, the colour and the suffix are known, the slab is well formed and the run is
// 3D. Throws SceneError (bad input, exit 1) with one line otherwise.
std::size_t checked_picture_frame(const PictureCommand& command);

// Draws the picture of a checked request; returns an empty string, or why it could not be drawn
// (the Python with h5py and matplotlib missing, the script failing).
std::string draw_picture(const PictureCommand& command, std::size_t frame);

// Checks, draws, prints one line; returns 0, or 2 when the picture could not be drawn.
int picture_command(const PictureCommand& command, std::ostream& out);

} // namespace grains
