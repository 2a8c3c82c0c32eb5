#pragma once
// The HDF5 virtual file driver of the run writer: POSIX I/O like HDF5's default `sec2` driver,
// plus an ordered commit, so that a run killed at any instant (SIGKILL, out-of-memory killer,
// crash) leaves a valid file holding every frame and series row whose write had returned.
//
// Why HDF5 alone does not give this. H5Fflush writes the dirty metadata one block after the
// other, in address order, so a process killed during a flush leaves a mix of old and new
// blocks; with the file growing, new blocks have the highest addresses and are written last,
// after the old blocks that already point to them. Between flushes, the metadata cache may
// evict dirty blocks, and blocks freed since the last flush may be reused (H5MF_xfree shrinks
// the end of the allocated space even with H5F_FSPACE_STRATEGY_NONE) and overwritten while
// the file on disk still points to them.
//
// What this driver does. Let C be the size of the file at the last commit: every byte below C
// is described by the metadata on disk.
//   1. A write at or past C (new space) goes to the file at once: nothing on disk points there.
//   2. A write below C (an in-place update: the superblock, a B-tree node, a heap, an object
//      header, a partly filled series chunk) is held in memory; reads see it.
//   3. Freed space is never handed back (the `free` callback drops it), so the end of the
//      allocated space only grows and every allocation is new space.
//   4. At a flush (H5Fflush, after the library has written all its dirty metadata), the held
//      writes are applied in an order where every prefix leaves a readable file:
//        superblock (only the end-of-file address changes: more space, nothing referenced);
//        raw data (series rows beyond the current length, invisible until the length grows);
//        global heap (a string's new value beside the old one);
//        local heaps: a heap whose data block lives apart from its prefix changes in two
//        blocks, and a torn pair is unreadable whichever goes first (the old free-list head
//        would point into a new name, or the new head into old free space), so the prefix
//        is first written with an empty free list, valid with the old and the new data, then
//        the data block, then the prefix itself;
//        v1 B-tree nodes from the root down, then symbol-table nodes (a parent points to a
//        new, complete node before a split node loses the entries it moved: at worst a name
//        is listed twice for an instant, never lost);
//        object headers last (a series' length grows only when its rows are in place).
//      Then C becomes the current end of the file.
// So at every instant the file on disk is the last commit plus new space that nothing points
// to, or, during a commit, the last commit with a prefix of these ordered updates applied.
// Each update is one write of one block; the tests replay a run write by write and read the
// file after every prefix (tests/core/run_writer_test.cpp).
//
// Scope. The order is written for the structures the run writer creates: the earliest file
// format HDF5 1.10 offers with H5F_FSPACE_STRATEGY_NONE (superblock version 2, whose file-space
// message needs HDF5 1.10 to read; v1 object headers, symbol-table groups, v1 B-tree chunk
// indexes, 8-byte offsets and lengths). Nothing is fsync'ed: a killed process loses nothing
// the kernel has accepted, but an operating-system crash or a power cut can reorder writes.
// There is no file locking, so that h5py or ParaView can read a run while it is written.
#include "core/hdf5_file.hpp"

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>

namespace grains::hdf5 {

// One operation that reached the file, for crash-consistency checks: a write of `bytes` at
// `offset`, or a change of the file's size to `offset` (then `bytes` is empty).
struct DiskEvent {
    enum class Kind { write, resize };
    Kind kind = Kind::write;
    std::uint64_t offset = 0;
    std::span<const std::byte> bytes;
};

using DiskEventObserver = std::function<void(const DiskEvent&)>;

struct CommitStatistics {
    std::uint64_t commits = 0;        // flushes
    std::uint64_t direct_writes = 0;  // writes to new space, issued at once
    std::uint64_t held_writes = 0;    // writes below the committed end, held until a commit
    std::uint64_t applied_writes = 0; // held writes applied by commits (repeats merged)
};

// A file-access property list that opens files with the commit driver. `observer`, if set,
// sees every operation on the file, in the order it is issued.
Handle commit_driver_access(const std::filesystem::path& file, DiskEventObserver observer = {});

// Statistics of a file opened with commit_driver_access().
CommitStatistics commit_statistics(hid_t file_id, const std::filesystem::path& file);

} // namespace grains::hdf5
