// Cost of writing one output frame with RunWriter: n grains (default 10^5, 3D) with 3n
// contacts carrying gap and status, plus a series row, as a run does at each output instant.
// Each frame is timed from write_frame() to the return of append_series(), so the figure
// includes both commits (H5Fflush through the commit driver) and the XDMF sidecar. Reported:
// median and maximum over the frames, and the throughput.
//
//   grains_bench_output_write [grains] [frames] [file] [dimension]
//
// Without `file`, the run goes to output_write_bench.h5 and is removed afterwards; with it, the
// run and its sidecar are kept (docs/output.md uses them for the ParaView check). The file
// goes to the page cache: the figure is what a run pays, not the disk's speed (nothing is
// fsync'ed; docs/output.md says why).
#include "core/run_writer.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <vector>

using namespace grains;

namespace {

template <int D>
int run(std::size_t n, std::size_t frames, const std::filesystem::path& file, bool keep) {
    Scene<D> scene;
    scene.duration = 1.0;
    scene.output_interval = 0.01;
    std::mt19937_64 random(1);
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    const auto random_vector = [&] {
        Vec<D> v;
        for (int a = 0; a < D; ++a) {
            v[a] = uniform(random);
        }
        return v;
    };
    for (std::size_t g = 0; g < n; ++g) {
        add_grain<D>(scene, random_vector(), random_vector() - Vec<D>::Constant(0.5),
                     0.01 * (1.0 + uniform(random)), 1.0);
    }
    State<D> state = scene.initial;
    FrameContacts<D> contacts;
    const std::size_t m = 3 * n;
    for (std::size_t k = 0; k < m; ++k) {
        contacts.i.push_back(static_cast<std::uint32_t>(k % n));
        contacts.j.push_back(static_cast<std::uint32_t>((k * 7 + 1) % n));
        contacts.shift.push_back({});
        contacts.normal.push_back(random_vector().normalized());
        contacts.force.push_back(random_vector());
        contacts.gap.push_back(-1e-4 * uniform(random));
        contacts.status.push_back(static_cast<std::uint8_t>(k % 3));
    }
    const std::vector<std::string> names{"kinetic_energy", "elastic_energy", "contacts"};
    const std::vector<double> values{1.0, 2.0, static_cast<double>(m)};

    std::vector<double> seconds;
    {
        RunWriter<D> writer(file, scene, "md", names);
        for (std::size_t f = 0; f < frames; ++f) {
            state.time = 0.01 * static_cast<double>(f);
            for (std::size_t g = 0; g < n; ++g) {
                state.position[g] += 0.01 * state.velocity[g]; // the data changes
            }
            const auto start = std::chrono::steady_clock::now();
            writer.write_frame(state, contacts);
            writer.append_series(state.time, values);
            const auto stop = std::chrono::steady_clock::now();
            seconds.push_back(std::chrono::duration<double>(stop - start).count());
        }
        writer.finish("completed");
    }
    const double bytes = static_cast<double>(std::filesystem::file_size(file)) /
                         static_cast<double>(std::max<std::size_t>(frames, 1));
    std::sort(seconds.begin(), seconds.end());
    std::printf("dimension %d grains %zu contacts %zu frames %zu\n", D, n, m, frames);
    std::printf("file size per frame %.2f MB\n", bytes / 1e6);
    if (!seconds.empty()) {
        const double median = seconds[seconds.size() / 2];
        std::printf("write_frame + append_series: median %.2f ms, max %.2f ms, %.0f MB/s\n",
                    1e3 * median, 1e3 * seconds.back(), bytes / median / 1e6);
    }
    if (!keep) {
        std::filesystem::remove(file);
        std::filesystem::remove(std::filesystem::path(file).replace_extension(".xdmf"));
    }
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    const std::size_t n = argc > 1 ? std::strtoul(argv[1], nullptr, 10) : 100000;
    const std::size_t frames = argc > 2 ? std::strtoul(argv[2], nullptr, 10) : 20;
    const bool keep = argc > 3;
    const std::filesystem::path file = keep ? argv[3] : "output_write_bench.h5";
    const int dimension = argc > 4 ? std::atoi(argv[4]) : 3;
    if (dimension == 2) {
        return run<2>(n, frames, file, keep);
    }
    return run<3>(n, frames, file, keep);
}
