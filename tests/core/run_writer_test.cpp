#include "core/run_reader.hpp"
#include "core/run_writer.hpp"
#include "core/xdmf.hpp"
#include "tests/core/run_file_support.hpp"

#include <catch2/catch.hpp>

#include <array>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

using namespace grains;
using namespace grains::test;

namespace {

// Shape and element type of a dataset, read with the HDF5 C library directly (not through
// RunReader), as any other program would see it.
struct DatasetInfo {
    std::vector<hsize_t> shape;
    H5T_class_t type_class = H5T_NO_CLASS;
    std::size_t type_size = 0;
    H5T_sign_t sign = H5T_SGN_ERROR;
};

DatasetInfo dataset_info(hid_t file, const char* path) {
    DatasetInfo info;
    const hid_t dataset = H5Dopen2(file, path, H5P_DEFAULT);
    REQUIRE(dataset >= 0);
    const hid_t space = H5Dget_space(dataset);
    info.shape.resize(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space)));
    H5Sget_simple_extent_dims(space, info.shape.data(), nullptr);
    const hid_t type = H5Dget_type(dataset);
    info.type_class = H5Tget_class(type);
    info.type_size = H5Tget_size(type);
    if (info.type_class == H5T_INTEGER) {
        info.sign = H5Tget_sign(type);
    }
    H5Tclose(type);
    H5Sclose(space);
    H5Dclose(dataset);
    return info;
}

using Shape = std::vector<hsize_t>;

template <int D>
void write_small_run(const std::filesystem::path& file, std::size_t grains, std::size_t walls,
                     std::size_t frames, RunWriterOptions options = {}) {
    const Scene<D> scene = run_scene<D>(grains, walls, true);
    RunWriter<D> writer(file, scene, "md", run_series_names(), std::move(options));
    for (std::size_t k = 0; k < frames; ++k) {
        writer.write_frame(run_state<D>(grains, walls, k),
                           run_contacts<D>(grains, walls, k, /*optional_fields=*/true));
        writer.append_series(run_series_time(k), run_series_values(k));
    }
    writer.finish("completed");
}

std::vector<char> file_bytes(const std::filesystem::path& file) {
    std::ifstream in(file, std::ios::binary);
    return std::vector<char>(std::istreambuf_iterator<char>(in), {});
}

// Runs `body` with the process's stderr sent to a pipe; returns what was written to it.
template <class Body>
std::string captured_stderr(Body body) {
    std::fflush(stderr);
    int pipe_ends[2];
    REQUIRE(pipe(pipe_ends) == 0);
    const int saved = dup(2);
    dup2(pipe_ends[1], 2);
    close(pipe_ends[1]);
    try {
        body();
    } catch (...) {
        std::fflush(stderr);
        dup2(saved, 2);
        close(saved);
        close(pipe_ends[0]);
        throw;
    }
    std::fflush(stderr);
    dup2(saved, 2);
    close(saved);
    std::string text;
    std::array<char, 4096> buffer{};
    ssize_t got = 0;
    while ((got = read(pipe_ends[0], buffer.data(), buffer.size())) > 0) {
        text.append(buffer.data(), static_cast<std::size_t>(got));
    }
    close(pipe_ends[0]);
    return text;
}

} // namespace

TEST_CASE("the writer stores the documented layout", "[core][output]") {
    ScratchFolder folder("layout");
    const std::size_t n = 7;
    const std::size_t walls = 2;
    write_small_run<3>(folder / "run3.h5", n, walls, 3);
    write_small_run<2>(folder / "run2.h5", n, 0, 2);

    const hid_t f3 = H5Fopen((folder / "run3.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    REQUIRE(f3 >= 0);
    for (const char* name : {"diameter", "density", "mass", "inertia"}) {
        const DatasetInfo g = dataset_info(f3, (std::string("/grains/") + name).c_str());
        CHECK(g.shape == Shape{n});
        CHECK(g.type_class == H5T_FLOAT);
        CHECK(g.type_size == 8);
    }
    for (const char* name : {"normal", "velocity", "point"}) {
        CHECK(dataset_info(f3, (std::string("/walls/") + name).c_str()).shape == Shape{walls, 3});
    }
    CHECK(dataset_info(f3, "/series/time").shape == Shape{3});
    CHECK(dataset_info(f3, "/series/kinetic_energy").shape == Shape{3});
    CHECK(dataset_info(f3, "/frames/000002/position").shape == Shape{n, 3});
    CHECK(dataset_info(f3, "/frames/000002/velocity").shape == Shape{n, 3});
    CHECK(dataset_info(f3, "/frames/000002/angular_velocity").shape == Shape{n, 3});
    CHECK(dataset_info(f3, "/frames/000002/orientation").shape == Shape{n, 4});
    const DatasetInfo image = dataset_info(f3, "/frames/000002/image");
    CHECK(image.shape == Shape{n, 3});
    CHECK((image.type_class == H5T_INTEGER && image.type_size == 4 && image.sign == H5T_SGN_2));
    CHECK(dataset_info(f3, "/frames/000002/wall_point").shape == Shape{walls, 3});
    const std::size_t m = run_contacts<3>(n, walls, 2, true).size();
    const DatasetInfo i = dataset_info(f3, "/frames/000002/contacts/i");
    CHECK(i.shape == Shape{m});
    CHECK((i.type_class == H5T_INTEGER && i.type_size == 4 && i.sign == H5T_SGN_NONE));
    CHECK(dataset_info(f3, "/frames/000002/contacts/j").shape == Shape{m});
    CHECK(dataset_info(f3, "/frames/000002/contacts/shift").shape == Shape{m, 3});
    CHECK(dataset_info(f3, "/frames/000002/contacts/normal").shape == Shape{m, 3});
    CHECK(dataset_info(f3, "/frames/000002/contacts/force").shape == Shape{m, 3});
    CHECK(dataset_info(f3, "/frames/000002/contacts/gap").shape == Shape{m});
    const DatasetInfo status = dataset_info(f3, "/frames/000002/contacts/status");
    CHECK((status.type_class == H5T_INTEGER && status.type_size == 1));
    for (const char* name : {"layout", "method", "dimension", "scene", "version", "seed", "grains",
                             "walls", "status"}) {
        CHECK(H5Aexists(f3, name) > 0);
    }
    CHECK(H5Lexists(f3, "/box", H5P_DEFAULT) > 0);
    H5Fclose(f3);

    const hid_t f2 = H5Fopen((folder / "run2.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    REQUIRE(f2 >= 0);
    CHECK(dataset_info(f2, "/frames/000001/position").shape == Shape{n, 2});
    CHECK(dataset_info(f2, "/frames/000001/angular_velocity").shape == Shape{n, 1});
    CHECK(dataset_info(f2, "/frames/000001/orientation").shape == Shape{n, 1});
    CHECK(dataset_info(f2, "/frames/000001/image").shape == Shape{n, 2});
    CHECK(H5Lexists(f2, "/walls", H5P_DEFAULT) == 0);
    CHECK(H5Lexists(f2, "/frames/000001/wall_point", H5P_DEFAULT) == 0);
    H5Fclose(f2);
}

TEST_CASE("the writer rejects inconsistent input before touching the file", "[core][output]") {
    ScratchFolder folder("misuse");
    const Scene<2> scene = run_scene<2>(4, 1, false);
    RunWriterOptions quiet;
    quiet.sidecar = false;
    CHECK_THROWS_AS(RunWriter<2>(folder / "a.h5", scene, "md", {"time"}, quiet),
                    std::invalid_argument);
    CHECK_THROWS_AS(RunWriter<2>(folder / "a.h5", scene, "md", {"e", "e"}, quiet),
                    std::invalid_argument);
    CHECK_THROWS_AS(RunWriter<2>(folder / "a.h5", scene, "md", {"a/b"}, quiet),
                    std::invalid_argument);

    RunWriter<2> writer(folder / "run.h5", scene, "md", {"e"}, quiet);
    State<2> s = run_state<2>(4, 1, 0);
    const FrameContacts<2> c = run_contacts<2>(4, 1, 0, true);
    State<2> short_state = s;
    short_state.velocity.pop_back();
    CHECK_THROWS_AS(writer.write_frame(short_state, c), std::invalid_argument);
    State<2> no_walls = s;
    no_walls.wall_point.clear();
    CHECK_THROWS_AS(writer.write_frame(no_walls, c), std::invalid_argument);
    FrameContacts<2> bad = c;
    bad.j[0] = 5; // 4 grains + 1 wall: bodies 0 … 4
    CHECK_THROWS_AS(writer.write_frame(s, bad), std::invalid_argument);
    bad = c;
    bad.status[0] = 3;
    CHECK_THROWS_AS(writer.write_frame(s, bad), std::invalid_argument);
    bad = c;
    bad.gap.pop_back();
    CHECK_THROWS_AS(writer.write_frame(s, bad), std::invalid_argument);
    const std::array<double, 2> two{1.0, 2.0};
    CHECK_THROWS_AS(writer.append_series(0.0, two), std::invalid_argument);
    CHECK_THROWS_AS(writer.finish("done"), std::invalid_argument);
    const std::vector<std::uint32_t> four{1, 2, 3, 4};
    CHECK_THROWS_AS(writer.write_frame(s, c, {{"bounces", {1, 2, 3}}}), std::invalid_argument);
    CHECK_THROWS_AS(writer.write_frame(s, c, {{"velocity", four}}), std::invalid_argument);
    CHECK_THROWS_AS(writer.write_frame(s, c, {{"a/b", four}}), std::invalid_argument);
    CHECK_THROWS_AS(writer.write_frame(s, c, {{"n", four}, {"n", four}}), std::invalid_argument);
    CHECK(writer.frame_count() == 0);

    writer.write_frame(s, c, {{"bounces", four}});
    writer.finish("failed: solver diverged at t = 0.5");
    CHECK_THROWS_AS(writer.write_frame(s, c), std::logic_error);
    const RunReader run(folder / "run.h5");
    CHECK(run.frame_count() == 1);
    CHECK(run.status() == "failed: solver diverged at t = 0.5");
    CHECK(run.read_grain_counts(0, "bounces") == four);
}

TEST_CASE("writer errors name the file and HDF5 prints nothing", "[core][output]") {
    ScratchFolder folder("errors");
    const Scene<3> scene = run_scene<3>(2, 0, false);
    const std::filesystem::path file = folder / "missing_folder" / "run.h5";
    std::string message;
    const std::string printed = captured_stderr([&] {
        try {
            RunWriter<3> writer(file, scene, "md", {});
        } catch (const RunFileError& e) {
            message = e.what();
        }
    });
    CHECK(printed.empty());
    CHECK(message.find(file.string()) != std::string::npos);
    CHECK(message.find("cannot create the file") != std::string::npos);
    CHECK(message.find("No such file or directory") != std::string::npos);
    CHECK(message.find('\n') == std::string::npos); // one line, for logs and the terminal
}

TEST_CASE("an unfinished writer marks its run failed", "[core][output]") {
    ScratchFolder folder("unfinished");
    const Scene<2> scene = run_scene<2>(3, 0, false);
    try {
        RunWriter<2> writer(folder / "run.h5", scene, "cd", {"e"});
        writer.write_frame(run_state<2>(3, 0, 0), run_contacts<2>(3, 0, 0, false));
        throw std::runtime_error("the method diverged");
    } catch (const std::runtime_error&) {
    }
    const RunReader run(folder / "run.h5");
    CHECK(run.status().rfind("failed: ", 0) == 0);
    CHECK(run.frame_count() == 1);
    CHECK(run.method() == "cd");
}

TEST_CASE("a failed write keeps the file's last commit and the writer closes cleanly",
          "[core][output]") {
    // A disk that fills up after three frames: every later write fails. The writer reports the
    // first failure, its destructor closes the file without an error (a failed close leaves
    // HDF5 1.10 with a half-closed file that crashes it at exit) and the file keeps its frames.
    ScratchFolder folder("disk_full");
    const std::size_t n = 4;
    const Scene<2> scene = run_scene<2>(n, 0, false);
    bool full = false;
    RunWriterOptions options;
    options.disk_events = [&](const hdf5::DiskEvent&) {
        if (full) {
            throw std::runtime_error("no space left");
        }
    };
    std::string message;
    const std::string printed = captured_stderr([&] {
        try {
            RunWriter<2> writer(folder / "run.h5", scene, "md", run_series_names(), options);
            for (std::size_t k = 0; k < 6; ++k) {
                full = k == 3;
                writer.write_frame(run_state<2>(n, 0, k), run_contacts<2>(n, 0, k, true));
                writer.append_series(run_series_time(k), run_series_values(k));
            }
        } catch (const RunFileError& e) {
            message = e.what();
        }
    });
    CHECK(printed.empty());
    CHECK(message.find("run.h5") != std::string::npos);
    full = false;
    {
        const RunReader run(folder / "run.h5");
        CHECK(run.status() == "running"); // the last commit: nothing after the failure reached it
        REQUIRE(run.frame_count() == 3);
        CHECK(run.series_length() == 3);
        for (std::size_t k = 0; k < 3; ++k) {
            CHECK(identical(run.read_state<2>(k), run_state<2>(n, 0, k)));
        }
    }
    // The same path can be written again in this process: the failed file was closed.
    RunWriter<2> again(folder / "run.h5", scene, "md", run_series_names());
    again.finish("completed");
    CHECK(RunReader(folder / "run.h5").status() == "completed");
}

TEST_CASE("a second writer of the same file is refused, the first one's file stays valid",
          "[core][output]") {
    ScratchFolder folder("locked");
    const std::size_t n = 3;
    const Scene<2> scene = run_scene<2>(n, 0, false);
    RunWriter<2> first(folder / "run.h5", scene, "md", run_series_names());
    first.write_frame(run_state<2>(n, 0, 0), run_contacts<2>(n, 0, 0, false));
    first.append_series(run_series_time(0), run_series_values(0));
    std::string message;
    try {
        RunWriter<2> second(folder / "run.h5", scene, "cd", run_series_names());
    } catch (const RunFileError& e) {
        message = e.what();
    }
    CHECK(message.find("is being written by another run") != std::string::npos);
    first.write_frame(run_state<2>(n, 0, 1), run_contacts<2>(n, 0, 1, false));
    first.append_series(run_series_time(1), run_series_values(1));
    first.finish("interrupted");
    const RunReader run(folder / "run.h5");
    CHECK(run.status() == "interrupted");
    CHECK(run.method() == "md");
    CHECK(run.frame_count() == 2);
    // Released at finish: the file can be written again.
    RunWriter<2> third(folder / "run.h5", scene, "ed", {});
    third.finish("completed");
}

TEST_CASE("a reader sees the committed frames of a run being written", "[core][output]") {
    ScratchFolder folder("live");
    const std::size_t n = 5;
    const Scene<3> scene = run_scene<3>(n, 1, false);
    RunWriter<3> writer(folder / "run.h5", scene, "ed", run_series_names());
    for (std::size_t k = 0; k < 3; ++k) {
        writer.write_frame(run_state<3>(n, 1, k), run_contacts<3>(n, 1, k, false));
        writer.append_series(run_series_time(k), run_series_values(k));
    }
    {
        const RunReader live(folder / "run.h5");
        CHECK(live.status() == "running");
        CHECK(live.frame_count() == 3);
        CHECK(live.series_length() == 3);
        CHECK(identical(live.read_state<3>(2), run_state<3>(n, 1, 2)));
    }
    // A reader is a snapshot: HDF5 shares one open file within a process, so a new reader
    // sees newer commits once the older readers of the file are closed.
    writer.finish("completed");
    CHECK(RunReader(folder / "run.h5").status() == "completed");
}

TEST_CASE("the same run writes the same bytes", "[core][output]") {
    // Time stamps are off and nothing depends on addresses of memory: reruns are comparable
    // with cmp, and a changed byte means changed data.
    ScratchFolder folder("reproducible");
    RunWriterOptions options;
    options.sidecar = false;
    write_small_run<3>(folder / "a.h5", 20, 2, 12, options);
    write_small_run<3>(folder / "b.h5", 20, 2, 12, options);
    const std::vector<char> a = file_bytes(folder / "a.h5");
    CHECK(a.size() > 10000);
    CHECK(a == file_bytes(folder / "b.h5"));
}

namespace {

struct RecordedEvent {
    bool resize = false;
    std::uint64_t offset = 0;
    std::vector<std::byte> bytes;
};

// The file a kill would leave, rebuilt event by event.
class ReplayFile {
  public:
    explicit ReplayFile(const std::filesystem::path& path)
        : descriptor_(open(path.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0644)) {
        REQUIRE(descriptor_ >= 0);
    }
    ~ReplayFile() { close(descriptor_); }
    ReplayFile(const ReplayFile&) = delete;
    ReplayFile& operator=(const ReplayFile&) = delete;

    void apply(const RecordedEvent& e) {
        if (e.resize) {
            REQUIRE(ftruncate(descriptor_, static_cast<off_t>(e.offset)) == 0);
            size_ = e.offset;
            return;
        }
        REQUIRE(pwrite(descriptor_, e.bytes.data(), e.bytes.size(), static_cast<off_t>(e.offset)) ==
                static_cast<ssize_t>(e.bytes.size()));
        size_ = std::max<std::uint64_t>(size_, e.offset + e.bytes.size());
    }
    std::uint64_t size() const { return size_; }

  private:
    int descriptor_ = -1;
    std::uint64_t size_ = 0;
};

} // namespace

TEST_CASE("every prefix of the disk writes leaves a valid run file", "[core][output][crash]") {
    // Crash states at write granularity: the run is recorded write by write, the file is
    // rebuilt after each prefix of the writes, as a kill at that instant would leave it, and
    // read back. 180 frames of 3 grains reach the splits of the frames group's symbol-table
    // nodes (every ~4 frames) and of its B-tree root (past 32 nodes), the moves of its local
    // heap, and, with 2-row series chunks, a split of the chunk index.
    ScratchFolder folder("replay");
    const std::size_t n = 3;
    const std::size_t walls = 1;
    const std::size_t frames = 180;
    const Scene<2> scene = run_scene<2>(n, walls, true);
    std::vector<RecordedEvent> events;
    RunWriterOptions options;
    options.sidecar = false;
    options.series_chunk_rows = 2;
    options.disk_events = [&](const hdf5::DiskEvent& e) {
        events.push_back({e.kind == hdf5::DiskEvent::Kind::resize, e.offset,
                          std::vector<std::byte>(e.bytes.begin(), e.bytes.end())});
    };
    std::vector<std::size_t> frame_returned; // events issued when write_frame k returned
    std::vector<std::size_t> row_returned;
    std::size_t created = 0;
    std::size_t finished = 0;
    std::uint64_t held_writes = 0;
    {
        RunWriter<2> writer(folder / "run.h5", scene, "md", run_series_names(), options);
        created = events.size();
        for (std::size_t k = 0; k < frames; ++k) {
            writer.write_frame(run_state<2>(n, walls, k), run_contacts<2>(n, walls, k, k % 2 == 0));
            frame_returned.push_back(events.size());
            writer.append_series(run_series_time(k), run_series_values(k));
            row_returned.push_back(events.size());
        }
        held_writes = writer.commit_statistics().held_writes;
        writer.finish("completed");
        finished = events.size();
    }
    CHECK(held_writes > 4 * frames); // in-place updates are exercised, not avoided

    const std::filesystem::path replay = folder / "replay.h5";
    ReplayFile image(replay);
    for (std::size_t p = 0; p < created; ++p) {
        image.apply(events[p]);
    }
    std::uint64_t committed_size = image.size();
    std::size_t frames_done = 0;
    std::size_t rows_done = 0;
    std::size_t checked = 0;
    for (std::size_t p = created; p <= events.size(); ++p) {
        // p events have reached the file.
        while (frames_done < frames && frame_returned[frames_done] <= p) {
            ++frames_done;
        }
        while (rows_done < frames && row_returned[rows_done] <= p) {
            ++rows_done;
        }
        const bool boundary = p == created || p == finished ||
                              (frames_done > 0 && frame_returned[frames_done - 1] == p) ||
                              (rows_done > 0 && row_returned[rows_done - 1] == p);
        const bool in_place =
            p > created && !events[p - 1].resize && events[p - 1].offset < committed_size;
        const bool early = frames_done < 12;
        if (boundary) {
            committed_size = image.size();
        }
        if (boundary || in_place || early) {
            ++checked;
            INFO("after " << p << " of " << events.size() << " writes; " << frames_done
                          << " frames and " << rows_done << " rows returned");
            const RunReader run(replay);
            const std::size_t f = run.frame_count();
            const std::size_t s = run.series_length();
            REQUIRE(f >= frames_done);
            REQUIRE(f <= frames_done + 1);
            REQUIRE(s >= rows_done);
            REQUIRE(s <= rows_done + 1);
            REQUIRE(s <= f);
            REQUIRE(f <= s + 1);
            if (p >= finished) {
                REQUIRE(run.status() == "completed");
            } else if (rows_done < frames) {
                REQUIRE(run.status() == "running");
            }
            // Every frame on full checks, the newest two otherwise.
            const std::size_t first = boundary && frames_done % 30 == 0 ? 0 : (f > 2 ? f - 2 : 0);
            for (std::size_t k = first; k < f; ++k) {
                REQUIRE(identical(run.read_state<2>(k), run_state<2>(n, walls, k)));
                REQUIRE(
                    identical(run.read_contacts<2>(k), run_contacts<2>(n, walls, k, k % 2 == 0)));
            }
            const std::vector<double> time = run.read_series("time");
            const std::vector<double> energy = run.read_series("kinetic_energy");
            for (std::size_t r = 0; r < s; ++r) {
                REQUIRE(time[r] == run_series_time(r));
                REQUIRE(energy[r] == run_series_values(r)[0]);
            }
        }
        if (p < events.size()) {
            image.apply(events[p]);
        }
    }
    CHECK(checked > 2 * frames);
    WARN(checked << " crash states of " << events.size() << " writes checked");
}

namespace {

// The child of the kill test: writes frames and series rows until killed, reporting on `report`
// after each call returns ('c' created, 'f' frame, 's' series row).
template <int D>
[[noreturn]] void write_until_killed(const std::filesystem::path& file, std::size_t n,
                                     std::size_t walls, int report) {
    try {
        const Scene<D> scene = run_scene<D>(n, walls, true);
        RunWriter<D> writer(file, scene, "md", run_series_names());
        const auto say = [report](char what) {
            if (write(report, &what, 1) != 1) {
                _exit(4);
            }
        };
        say('c');
        for (std::size_t k = 0; k < 100000; ++k) {
            writer.write_frame(run_state<D>(n, walls, k), run_contacts<D>(n, walls, k, k % 3 != 0));
            say('f');
            writer.append_series(run_series_time(k), run_series_values(k));
            say('s');
        }
    } catch (...) {
        _exit(3);
    }
    _exit(5); // never killed: the parent failed to stop it
}

struct KillOutcome {
    std::size_t frames_returned = 0;
    std::size_t rows_returned = 0;
    std::size_t frames_found = 0;
    std::size_t rows_found = 0;
};

template <int D>
KillOutcome kill_and_check(const std::filesystem::path& file, std::size_t n, std::size_t walls,
                           std::chrono::microseconds delay) {
    int pipe_ends[2];
    REQUIRE(pipe(pipe_ends) == 0);
    std::fflush(nullptr);
    const pid_t child = fork();
    REQUIRE(child >= 0);
    if (child == 0) {
        close(pipe_ends[0]);
        write_until_killed<D>(file, n, walls, pipe_ends[1]);
    }
    close(pipe_ends[1]);
    char first = 0;
    REQUIRE(read(pipe_ends[0], &first, 1) == 1); // the file exists and is valid from here on
    REQUIRE(first == 'c');
    std::this_thread::sleep_for(delay);
    kill(child, SIGKILL);
    int status = 0;
    waitpid(child, &status, 0);
    REQUIRE(WIFSIGNALED(status));
    KillOutcome outcome;
    std::array<char, 4096> buffer{};
    ssize_t got = 0;
    while ((got = read(pipe_ends[0], buffer.data(), buffer.size())) > 0) {
        for (ssize_t b = 0; b < got; ++b) {
            outcome.frames_returned += buffer[b] == 'f';
            outcome.rows_returned += buffer[b] == 's';
        }
    }
    close(pipe_ends[0]);

    const RunReader run(file);
    outcome.frames_found = run.frame_count();
    outcome.rows_found = run.series_length();
    CHECK(run.status() == "running");
    CHECK(outcome.frames_found >= outcome.frames_returned);
    CHECK(outcome.frames_found <= outcome.frames_returned + 1);
    CHECK(outcome.rows_found >= outcome.rows_returned);
    CHECK(outcome.rows_found <= outcome.rows_returned + 1);
    CHECK(outcome.rows_found <= outcome.frames_found);
    CHECK(outcome.frames_found <= outcome.rows_found + 1);
    for (std::size_t k = 0; k < outcome.frames_found; ++k) {
        REQUIRE(identical(run.read_state<D>(k), run_state<D>(n, walls, k)));
        REQUIRE(identical(run.read_contacts<D>(k), run_contacts<D>(n, walls, k, k % 3 != 0)));
    }
    const std::vector<double> time = run.read_series("time");
    const std::vector<double> energy = run.read_series("kinetic_energy");
    const std::vector<double> contacts = run.read_series("contacts");
    for (std::size_t r = 0; r < outcome.rows_found; ++r) {
        REQUIRE(time[r] == run_series_time(r));
        REQUIRE(energy[r] == run_series_values(r)[0]);
        REQUIRE(contacts[r] == run_series_values(r)[1]);
    }
    // The sidecar, once there is one, lists committed frames only and was replaced whole.
    if (std::filesystem::exists(xdmf_sidecar_path(file))) {
        std::ifstream sidecar(xdmf_sidecar_path(file));
        const std::string xml((std::istreambuf_iterator<char>(sidecar)), {});
        std::size_t grids = 0;
        for (std::size_t at = xml.find("GridType=\"Uniform\""); at != std::string::npos;
             at = xml.find("GridType=\"Uniform\"", at + 1)) {
            ++grids;
        }
        CHECK(xml.size() >= 8);
        CHECK(xml.substr(xml.size() - 8) == "</Xdmf>\n");
        CHECK(grids >= 1);
        CHECK(grids <= outcome.frames_found);
    }
    return outcome;
}

} // namespace

TEST_CASE("a writer killed at random instants leaves every returned frame",
          "[core][output][crash]") {
    // SIGKILL cannot be caught: what is on disk at that instant is what a reader gets. The
    // instants are drawn from a seeded generator, a fraction of a second after creation.
    // GRAINS_KILL_TRIALS=N runs N trials instead of 24 (docs/output.md reports a long run).
    ScratchFolder folder("killed");
    std::mt19937_64 random(20240917);
    std::uniform_int_distribution<int> delay_us(0, 250000);
    std::size_t in_flight = 0;
    std::size_t frames_total = 0;
    const char* trials_setting = std::getenv("GRAINS_KILL_TRIALS");
    const int trials = trials_setting != nullptr ? std::atoi(trials_setting) : 24;
    for (int trial = 0; trial < trials; ++trial) {
        const std::filesystem::path file = folder / ("run" + std::to_string(trial) + ".h5");
        const std::chrono::microseconds delay(delay_us(random));
        INFO("trial " << trial << ", killed after " << delay.count() << " µs");
        const KillOutcome o = trial % 2 == 0 ? kill_and_check<3>(file, 300, 2, delay)
                                             : kill_and_check<2>(file, 300, 2, delay);
        in_flight += (o.frames_found > o.frames_returned) + (o.rows_found > o.rows_returned);
        frames_total += o.frames_found;
        std::filesystem::remove(file);
        std::filesystem::remove(xdmf_sidecar_path(file));
    }
    // Informational: how often the kill fell after a commit but before the call returned.
    WARN(trials << " kills: " << frames_total << " frames checked, " << in_flight
                << " outputs committed whose call had not returned");
    CHECK(frames_total > 0);
}

TEST_CASE("h5py reads the shapes docs/output.md documents", "[core][output][h5py]") {
    // Debian's python3-h5py is the post-processing tool of the project; it lives with
    // /usr/bin/python3 (not a python3 found first on PATH).
    if (std::system("/usr/bin/python3 -c 'import h5py' > /dev/null 2>&1") != 0) {
        WARN("skipped: /usr/bin/python3 with h5py is not installed");
        return;
    }
    ScratchFolder folder("h5py");
    write_small_run<2>(folder / "run2.h5", 6, 1, 2);
    write_small_run<3>(folder / "run3.h5", 6, 0, 2);
    const std::filesystem::path script = folder / "check.py";
    std::ofstream(script) << R"(import sys, h5py
f2 = h5py.File(sys.argv[1], 'r'); f3 = h5py.File(sys.argv[2], 'r')
m = len(f2['frames/000001/contacts/i'])
checks = [
    (f2.attrs['dimension'], 2), (f2.attrs['status'], 'completed'), (f2.attrs['method'], 'md'),
    (f2['frames/000001/position'].shape, (6, 2)), (f2['frames/000001/angular_velocity'].shape, (6, 1)),
    (f2['frames/000001/orientation'].shape, (6, 1)), (f2['frames/000001/image'].dtype.str, '<i4'),
    (f2['frames/000001/wall_point'].shape, (1, 2)), (f2['walls/normal'].shape, (1, 2)),
    (f2['frames/000001/contacts/shift'].shape, (m, 2)), (f2['frames/000001/contacts/j'].dtype.str, '<u4'),
    (f2['frames/000001/contacts/status'].dtype.str, '|u1'), (list(f2['series'].attrs['names']), ['kinetic_energy', 'contacts']),
    (f2['series/time'].shape, (2,)), (f2['frames/000001'].attrs['time'], f2['series/time'][1]),
    (list(f2['box'].attrs['periodic']), [1, 0]),
    (f3['frames/000001/orientation'].shape, (6, 4)), (f3['frames/000001/angular_velocity'].shape, (6, 3)),
    (f3['grains/diameter'].shape, (6,)), ('walls' in f3, False), (int(f3.attrs['seed']), 0xfeedbeefcafe1234),
]
bad = [(i, a, b) for i, (a, b) in enumerate(checks) if a != b]
print(bad if bad else 'ok')
sys.exit(1 if bad else 0)
)";
    const std::string command =
        "/usr/bin/python3 " + script.string() + " " + (folder / "run2.h5").string() + " " +
        (folder / "run3.h5").string() + " > " + (folder / "out.txt").string() + " 2>&1";
    const int status = std::system(command.c_str());
    std::ifstream out(folder / "out.txt");
    const std::string text((std::istreambuf_iterator<char>(out)), {});
    INFO(text);
    CHECK(status == 0);
}
