#include "core/hdf5_commit_driver.hpp"

#include <H5FDpublic.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace grains::hdf5 {

namespace {

// The largest address a signed 64-bit file offset can hold, as in HDF5's sec2 driver.
constexpr haddr_t max_address = (haddr_t(1) << (8 * sizeof(off_t) - 1)) - 1;

// Driver information carried by the file-access property list.
struct DriverInfo {
    DiskEventObserver observer;
};

struct HeldWrite {
    haddr_t address = 0;
    H5FD_mem_t type = H5FD_MEM_DEFAULT;
    std::vector<std::byte> bytes;

    haddr_t end() const { return address + bytes.size(); }
};

struct FileState {
    int descriptor = -1;
    dev_t device = 0;
    ino_t inode = 0;
    haddr_t end_of_allocation = 0; // EOA: set by the library
    haddr_t end_of_file = 0;       // the file's physical size
    haddr_t committed = 0;         // every byte below is described by the file on disk
    std::vector<HeldWrite> held;   // in issue order
    DiskEventObserver observer;
    CommitStatistics statistics;
    // A write or resize of the file failed (disk full, I/O error): from then on nothing reaches
    // the disk, as if the process had died at that instant, so the file keeps what a kill there
    // would leave (its last commit). Later writes are held in memory for the library's reads,
    // commits fail, and closing succeeds: a close that fails leaves HDF5 1.10 with a
    // half-closed file that crashes it at exit (SIGSEGV in H5F__close_cb).
    bool failed = false;
};

// HDF5 sees the first member only; the C++ state lives beside it.
struct DriverFile {
    H5FD_t base;
    FileState* state;
};

FileState& state_of(const H5FD_t* file) {
    return *reinterpret_cast<const DriverFile*>(file)->state;
}

herr_t push_error(const char* function, hid_t minor, const std::string& message) {
    H5Epush2(H5E_DEFAULT, __FILE__, function, __LINE__, H5E_ERR_CLS, H5E_VFL, minor, "%s",
             message.c_str());
    return -1;
}

std::string system_error(const char* what) {
    return std::string(what) + ": " + std::strerror(errno);
}

// Tells the observer; an exception must not cross HDF5's C frames, so it becomes a failed
// write.
bool notify(FileState& s, DiskEvent::Kind kind, haddr_t offset, const std::byte* data,
            std::size_t size) {
    if (s.observer) {
        try {
            s.observer(DiskEvent{kind, offset, std::span<const std::byte>(data, size)});
        } catch (...) {
            errno = ECANCELED;
            return false;
        }
    }
    return true;
}

bool write_all(FileState& s, haddr_t address, const std::byte* data, std::size_t size) {
    if (!notify(s, DiskEvent::Kind::write, address, data, size)) {
        s.failed = true;
        return false;
    }
    std::size_t done = 0;
    while (done < size) {
        const ssize_t n =
            pwrite(s.descriptor, data + done, size - done, static_cast<off_t>(address + done));
        if (n < 0) {
            if (errno == EINTR) {
                continue;
            }
            s.failed = true;
            return false;
        }
        done += static_cast<std::size_t>(n);
    }
    s.end_of_file = std::max(s.end_of_file, address + size);
    return true;
}

bool resize(FileState& s, haddr_t size) {
    if (!notify(s, DiskEvent::Kind::resize, size, nullptr, 0)) {
        s.failed = true;
        return false;
    }
    if (ftruncate(s.descriptor, static_cast<off_t>(size)) != 0) {
        s.failed = true;
        return false;
    }
    s.end_of_file = size;
    return true;
}

// A local heap's prefix, for files with 8-byte offsets and lengths (HDF5's default, which the
// writer uses): "HEAP", version, 3 reserved bytes, data segment size, offset of the head of the
// free list, data segment address.
constexpr std::size_t heap_prefix_size = 32;
constexpr std::size_t heap_free_list_offset = 16;
constexpr std::uint64_t heap_free_list_none = 1; // H5HL_FREE_NULL

bool is_heap_prefix(const HeldWrite& w) {
    return w.type == H5FD_MEM_LHEAP && w.bytes.size() == heap_prefix_size &&
           std::memcmp(w.bytes.data(), "HEAP", 4) == 0;
}

// Commit order of a held write (lower first): see the header. Within a rank, B-tree nodes go
// from the root down (their level is the byte after the "TREE" signature and node type), then
// by address.
struct CommitRank {
    int kind = 0;
    int order = 0;
    auto operator<=>(const CommitRank&) const = default;
};

CommitRank commit_rank(const HeldWrite& w) {
    switch (w.type) {
    case H5FD_MEM_SUPER:
        return {0, 0};
    case H5FD_MEM_DRAW:
        return {1, 0};
    case H5FD_MEM_GHEAP:
        return {2, 0};
    case H5FD_MEM_LHEAP:
        // A heap whose data block lives apart from its prefix changes in two blocks, and a
        // torn pair is unreadable whichever goes first: the old free-list head would point
        // into a new name, or the new head into old free space. So the prefix is first
        // written with an empty free list (valid with the old and the new data), then the
        // data block, then the prefix itself (order 0, 1, 2).
        return {3, is_heap_prefix(w) ? 2 : 1};
    case H5FD_MEM_BTREE:
        if (w.bytes.size() > 5 && std::memcmp(w.bytes.data(), "TREE", 4) == 0) {
            return {4, -static_cast<int>(std::to_integer<unsigned char>(w.bytes[5]))};
        }
        return {5, 0}; // symbol-table nodes ("SNOD"), the leaves of a group's B-tree
    case H5FD_MEM_OHDR:
        return {7, 0};
    default:
        return {6, 0};
    }
}

// Applies the held writes in commit order; afterwards every byte of the file is committed.
bool commit(FileState& s) {
    if (s.failed) {
        errno = EIO;
        return false;
    }
    ++s.statistics.commits;
    // The superblock about to be written records the end of the allocated space: the file
    // must reach it, or HDF5 would call the file truncated.
    if (s.end_of_file < s.end_of_allocation && !resize(s, s.end_of_allocation)) {
        return false;
    }
    std::vector<HeldWrite>& held = s.held;
    // Give each held write the final content of its range, so that the order of application
    // does not change the result where held writes overlap.
    for (std::size_t a = 0; a < held.size(); ++a) {
        for (std::size_t b = a + 1; b < held.size(); ++b) {
            const haddr_t lo = std::max(held[a].address, held[b].address);
            const haddr_t hi = std::min(held[a].end(), held[b].end());
            if (lo < hi) {
                std::memcpy(held[a].bytes.data() + (lo - held[a].address),
                            held[b].bytes.data() + (lo - held[b].address), hi - lo);
            }
        }
    }
    struct Step {
        CommitRank rank;
        haddr_t address;
        const std::byte* bytes;
        std::size_t size;
    };
    std::vector<Step> steps;
    std::vector<std::array<std::byte, heap_prefix_size>> cleared_prefixes;
    cleared_prefixes.reserve(held.size());
    for (const HeldWrite& w : held) {
        steps.push_back({commit_rank(w), w.address, w.bytes.data(), w.bytes.size()});
        if (is_heap_prefix(w)) {
            std::array<std::byte, heap_prefix_size>& p = cleared_prefixes.emplace_back();
            std::memcpy(p.data(), w.bytes.data(), heap_prefix_size);
            for (std::size_t b = 0; b < 8; ++b) { // little-endian length
                p[heap_free_list_offset + b] =
                    static_cast<std::byte>((heap_free_list_none >> (8 * b)) & 0xff);
            }
            steps.push_back({{3, 0}, w.address, p.data(), p.size()});
        }
    }
    std::stable_sort(steps.begin(), steps.end(), [](const Step& x, const Step& y) {
        return x.rank != y.rank ? x.rank < y.rank : x.address < y.address;
    });
    for (const Step& step : steps) {
        if (!write_all(s, step.address, step.bytes, step.size)) {
            return false;
        }
    }
    s.statistics.applied_writes += held.size();
    held.clear();
    s.committed = std::max(s.end_of_file, s.end_of_allocation);
    return true;
}

// ---- callbacks -----------------------------------------------------------------------------

void* info_copy(const void* info) {
    try {
        return new DriverInfo(*static_cast<const DriverInfo*>(info));
    } catch (...) {
        return nullptr;
    }
}

herr_t info_free(void* info) {
    delete static_cast<DriverInfo*>(info);
    return 0;
}

void* info_get(H5FD_t* file) {
    try {
        return new DriverInfo{state_of(file).observer};
    } catch (...) {
        return nullptr;
    }
}

H5FD_t* driver_open(const char* name, unsigned flags, hid_t access, haddr_t maxaddr) {
    if (maxaddr == 0 || maxaddr == HADDR_UNDEF || maxaddr > max_address) {
        push_error(__func__, H5E_BADVALUE, "bad maximum address");
        return nullptr;
    }
    int mode = (flags & H5F_ACC_RDWR) != 0 ? O_RDWR : O_RDONLY;
    if ((flags & H5F_ACC_TRUNC) != 0) {
        mode |= O_TRUNC;
    }
    if ((flags & H5F_ACC_CREAT) != 0) {
        mode |= O_CREAT;
    }
    if ((flags & H5F_ACC_EXCL) != 0) {
        mode |= O_EXCL;
    }
    const int descriptor = open(name, mode | O_CLOEXEC, 0666);
    if (descriptor < 0) {
        push_error(__func__, H5E_CANTOPENFILE, system_error(name));
        return nullptr;
    }
    struct stat status {};
    if (fstat(descriptor, &status) != 0) {
        push_error(__func__, H5E_CANTOPENFILE, system_error(name));
        close(descriptor);
        return nullptr;
    }
    try {
        auto state = std::make_unique<FileState>();
        state->descriptor = descriptor;
        state->device = status.st_dev;
        state->inode = status.st_ino;
        state->end_of_file = static_cast<haddr_t>(status.st_size);
        state->committed = state->end_of_file;
        if (const auto* info = static_cast<const DriverInfo*>(H5Pget_driver_info(access))) {
            state->observer = info->observer;
        }
        if (!notify(*state, DiskEvent::Kind::resize, state->end_of_file, nullptr, 0)) {
            close(descriptor);
            push_error(__func__, H5E_CANTOPENFILE, "the disk-event observer failed");
            return nullptr;
        }
        auto* file = new DriverFile{};
        file->state = state.release();
        return &file->base;
    } catch (...) {
        close(descriptor);
        push_error(__func__, H5E_CANTALLOC, "out of memory");
        return nullptr;
    }
}

herr_t driver_close(H5FD_t* file) {
    auto* driver_file = reinterpret_cast<DriverFile*>(file);
    FileState& s = *driver_file->state;
    herr_t status = 0;
    if (!s.failed && !s.held.empty() && !commit(s)) {
        status = push_error(__func__, H5E_WRITEERROR, system_error("commit at close"));
    }
    if (close(s.descriptor) != 0 && status == 0) {
        status = push_error(__func__, H5E_CANTCLOSEFILE, system_error("close"));
    }
    delete driver_file->state;
    delete driver_file;
    return status;
}

int driver_compare(const H5FD_t* f1, const H5FD_t* f2) {
    const FileState& a = state_of(f1);
    const FileState& b = state_of(f2);
    if (a.device != b.device) {
        return a.device < b.device ? -1 : 1;
    }
    if (a.inode != b.inode) {
        return a.inode < b.inode ? -1 : 1;
    }
    return 0;
}

herr_t driver_query(const H5FD_t* /*file*/, unsigned long* flags) {
    // No metadata accumulator (it would merge writes of different kinds and hide their type
    // from the commit order), no aggregation (every allocation comes from the end of the
    // file), no sieve buffer (raw data goes straight to the driver).
    *flags = H5FD_FEAT_DEFAULT_VFD_COMPATIBLE;
    return 0;
}

herr_t driver_free(H5FD_t* /*file*/, H5FD_mem_t /*type*/, hid_t /*dxpl*/, haddr_t /*address*/,
                   hsize_t /*size*/) {
    // Dropped: space described by the file on disk must not be handed out again before the
    // next commit, and after it the loss is a few heap blocks outgrown per run.
    return 0;
}

haddr_t driver_get_eoa(const H5FD_t* file, H5FD_mem_t /*type*/) {
    return state_of(file).end_of_allocation;
}

herr_t driver_set_eoa(H5FD_t* file, H5FD_mem_t /*type*/, haddr_t address) {
    state_of(file).end_of_allocation = address;
    return 0;
}

haddr_t driver_get_eof(const H5FD_t* file, H5FD_mem_t /*type*/) {
    return state_of(file).end_of_file;
}

herr_t driver_get_handle(H5FD_t* file, hid_t /*access*/, void** handle) {
    *handle = &state_of(file);
    return 0;
}

herr_t driver_read(H5FD_t* file, H5FD_mem_t /*type*/, hid_t /*dxpl*/, haddr_t address, size_t size,
                   void* buffer) {
    FileState& s = state_of(file);
    if (address == HADDR_UNDEF || address + size < address ||
        address + size > s.end_of_allocation) {
        return push_error(__func__, H5E_OVERFLOW, "read past the end of the allocated space");
    }
    auto* out = static_cast<std::byte*>(buffer);
    std::size_t done = 0;
    while (done < size) {
        const ssize_t n =
            pread(s.descriptor, out + done, size - done, static_cast<off_t>(address + done));
        if (n < 0) {
            if (errno == EINTR) {
                continue;
            }
            return push_error(__func__, H5E_READERROR, system_error("pread"));
        }
        if (n == 0) {
            std::memset(out + done, 0, size - done); // past the end of the file: zeros
            break;
        }
        done += static_cast<std::size_t>(n);
    }
    for (const HeldWrite& w : s.held) {
        const haddr_t lo = std::max(address, w.address);
        const haddr_t hi = std::min(address + size, w.end());
        if (lo < hi) {
            std::memcpy(out + (lo - address), w.bytes.data() + (lo - w.address), hi - lo);
        }
    }
    return 0;
}

herr_t driver_write(H5FD_t* file, H5FD_mem_t type, hid_t /*dxpl*/, haddr_t address, size_t size,
                    const void* buffer) {
    FileState& s = state_of(file);
    if (address == HADDR_UNDEF || address + size < address ||
        address + size > s.end_of_allocation) {
        return push_error(__func__, H5E_OVERFLOW, "write past the end of the allocated space");
    }
    const auto* data = static_cast<const std::byte*>(buffer);
    if (s.failed) {
        // Held whole: nothing more reaches the disk (see FileState::failed).
        try {
            for (HeldWrite& w : s.held) {
                if (w.address == address && w.bytes.size() == size) {
                    std::memcpy(w.bytes.data(), data, size);
                    return 0;
                }
            }
            s.held.push_back(HeldWrite{address, type, std::vector<std::byte>(data, data + size)});
            return 0;
        } catch (const std::bad_alloc&) {
            return push_error(__func__, H5E_CANTALLOC, "out of memory holding a write");
        }
    }
    // A block that starts below the committed end and runs past it (a heap extended in place)
    // is split: the part in new space goes out now, so that held and direct bytes never
    // overlap.
    const std::size_t held_size =
        address < s.committed
            ? static_cast<std::size_t>(std::min<haddr_t>(s.committed - address, size))
            : 0;
    if (held_size < size) {
        ++s.statistics.direct_writes;
        if (!write_all(s, address + held_size, data + held_size, size - held_size)) {
            return push_error(__func__, H5E_WRITEERROR, system_error("pwrite"));
        }
    }
    if (held_size == 0) {
        return 0;
    }
    try {
        ++s.statistics.held_writes;
        // The library rewrites the same block at every flush: replace rather than pile up.
        for (HeldWrite& w : s.held) {
            if (w.address == address && w.bytes.size() == held_size) {
                std::memcpy(w.bytes.data(), data, held_size);
                w.type = type;
                return 0;
            }
        }
        s.held.push_back(HeldWrite{address, type, std::vector<std::byte>(data, data + held_size)});
        return 0;
    } catch (const std::bad_alloc&) {
        return push_error(__func__, H5E_CANTALLOC, "out of memory holding a write");
    }
}

herr_t driver_flush(H5FD_t* file, hid_t /*dxpl*/, hbool_t closing) {
    FileState& s = state_of(file);
    if (s.failed) {
        // The close of a file whose write failed succeeds (see FileState::failed); an explicit
        // commit reports the earlier failure.
        return closing ? 0
                       : push_error(__func__, H5E_WRITEERROR,
                                    "an earlier write failed: the file keeps its last commit");
    }
    if (!commit(s)) {
        return push_error(__func__, H5E_WRITEERROR, system_error("commit"));
    }
    return 0;
}

herr_t driver_truncate(H5FD_t* file, hid_t /*dxpl*/, hbool_t /*closing*/) {
    // Only ever grows the file to the allocated end: shrinking could cut committed bytes.
    FileState& s = state_of(file);
    if (s.failed) {
        return 0;
    }
    if (s.end_of_file < s.end_of_allocation && !resize(s, s.end_of_allocation)) {
        return push_error(__func__, H5E_SEEKERROR, system_error("ftruncate"));
    }
    return 0;
}

const H5FD_class_t commit_driver_class = {
    "grains_commit",      // name
    max_address,          // maxaddr
    H5F_CLOSE_WEAK,       // fc_degree
    nullptr,              // terminate
    nullptr,              // sb_size: no driver information in the superblock
    nullptr,              // sb_encode
    nullptr,              // sb_decode
    sizeof(DriverInfo),   // fapl_size
    info_get,             // fapl_get
    info_copy,            // fapl_copy
    info_free,            // fapl_free
    0,                    // dxpl_size
    nullptr,              // dxpl_copy
    nullptr,              // dxpl_free
    driver_open,          // open
    driver_close,         // close
    driver_compare,       // cmp
    driver_query,         // query
    nullptr,              // get_type_map
    nullptr,              // alloc: from the end of the allocated space
    driver_free,          // free
    driver_get_eoa,       // get_eoa
    driver_set_eoa,       // set_eoa
    driver_get_eof,       // get_eof
    driver_get_handle,    // get_handle
    driver_read,          // read
    driver_write,         // write
    driver_flush,         // flush
    driver_truncate,      // truncate
    nullptr,              // lock: none, readers may open a run being written
    nullptr,              // unlock
    H5FD_FLMAP_DICHOTOMY, // fl_map
};

hid_t driver_id(const std::filesystem::path& file) {
    // Registered once per process; HDF5 keeps the class until the library closes.
    static const hid_t id = H5FDregister(&commit_driver_class);
    return check(id, file, "register the commit file driver");
}

} // namespace

Handle commit_driver_access(const std::filesystem::path& file, DiskEventObserver observer) {
    Handle access = property_list(H5P_FILE_ACCESS, file);
    const DriverInfo info{std::move(observer)};
    check_status(H5Pset_driver(access.get(), driver_id(file), &info), file,
                 "select the commit file driver");
    return access;
}

CommitStatistics commit_statistics(hid_t file_id, const std::filesystem::path& file) {
    Handle access(check(H5Fget_access_plist(file_id), file, "get the file access list"), H5Pclose);
    if (H5Pget_driver(access.get()) != driver_id(file)) {
        throw RunFileError("run file '" + file.string() + "' is not open with the commit driver");
    }
    void* handle = nullptr;
    check_status(H5Fget_vfd_handle(file_id, access.get(), &handle), file, "get the driver");
    return static_cast<const FileState*>(handle)->statistics;
}

} // namespace grains::hdf5
