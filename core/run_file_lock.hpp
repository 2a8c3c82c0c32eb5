#pragma once
// The lock a RunWriter holds on its file, so that two runs given the same output do not both
// write it (two writers interleave their commits and leave a file HDF5 cannot read: "bad heap
// free list"). It is taken before the file is truncated and released when the file is closed.
//
// An open-file-description lock (fcntl F_OFD_SETLK, Linux ≥ 3.15) on the whole file: it
// belongs to the lock's own descriptor, so HDF5 opening and closing the same file in the same
// process does not release it (as it would a classic fcntl lock), and it is independent of the
// flock() locks HDF5's readers take (RunReader, h5py), which therefore still open a run being
// written. The kernel drops it when the process dies, so a killed run leaves no stale lock.
#include <filesystem>

namespace grains {

class RunFileLock {
  public:
    RunFileLock() = default;
    // Opens (creating if needed) and locks `file`; throws RunFileError if another writer holds
    // it. A file that cannot be opened, a device (/dev/null) or a file system without such
    // locks is left unlocked: creating the file then reports the error, or the run goes on.
    explicit RunFileLock(const std::filesystem::path& file);
    ~RunFileLock() { release(); }
    RunFileLock(const RunFileLock&) = delete;
    RunFileLock& operator=(const RunFileLock&) = delete;
    RunFileLock(RunFileLock&& other) noexcept : descriptor_(other.descriptor_) {
        other.descriptor_ = -1;
    }
    RunFileLock& operator=(RunFileLock&& other) noexcept;

    bool held() const { return descriptor_ >= 0; }
    void release();

  private:
    int descriptor_ = -1;
};

} // namespace grains
