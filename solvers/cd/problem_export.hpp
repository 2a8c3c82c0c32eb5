#pragma once
// A cd step's frictional contact problem written as an FCLib file (fclib_io.hpp), so that solver
// research can use our problems: the local form (W̃, q̃, μ) always; the global form (M, H, f, w,
// μ) when the law-form scaling S = 1/(1 + e) is the same for every component of a contact
// (e_N = e_T), which keeps the Coulomb law invariant under the scaling of H and r.
//
// Unknowns of the global form are the velocities and spins of the free grains touched by an
// active contact (fixed grains and walls enter w). M is their mass and inertia; column a of
// contact c in H maps them to u_a = F_a·(v_j + ω_j × a_j − v_i − ω_i × a_i); f = M v_free.
#include "solvers/cd/body_problem.hpp"

#include <filesystem>
#include <string>

namespace grains::cd {

template <int D>
void export_fclib(const BodyProblem<D>& problem, const std::filesystem::path& path,
                  const std::string& title);

extern template void export_fclib<2>(const BodyProblem<2>&, const std::filesystem::path&,
                                     const std::string&);
extern template void export_fclib<3>(const BodyProblem<3>&, const std::filesystem::path&,
                                     const std::string&);

} // namespace grains::cd
