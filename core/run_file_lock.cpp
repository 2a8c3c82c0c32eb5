#include "core/run_file_lock.hpp"

#include "core/hdf5_file.hpp"

#include <cerrno>
#include <utility>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace grains {

RunFileLock::RunFileLock(const std::filesystem::path& file) {
    const int descriptor = open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (descriptor < 0) {
        return;
    }
    // Devices (/dev/null, /dev/full) are not run files another run could spoil.
    struct stat status {};
    if (fstat(descriptor, &status) != 0 || !S_ISREG(status.st_mode)) {
        close(descriptor);
        return;
    }
    struct flock lock {};
    lock.l_type = F_WRLCK;
    lock.l_whence = SEEK_SET;
    lock.l_start = 0;
    lock.l_len = 0; // the whole file, whatever its length
    if (fcntl(descriptor, F_OFD_SETLK, &lock) == 0) {
        descriptor_ = descriptor;
        return;
    }
    const int error = errno;
    close(descriptor);
    if (error == EAGAIN || error == EACCES) {
        throw RunFileError("run file '" + file.string() +
                           "' is being written by another run (it holds the file's lock): give "
                           "each run its own --out");
    }
}

RunFileLock& RunFileLock::operator=(RunFileLock&& other) noexcept {
    if (this != &other) {
        release();
        descriptor_ = std::exchange(other.descriptor_, -1);
    }
    return *this;
}

void RunFileLock::release() {
    if (descriptor_ >= 0) {
        close(descriptor_);
        descriptor_ = -1;
    }
}

} // namespace grains
