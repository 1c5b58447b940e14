#pragma once
/// \file io/read_file.hpp
/// The one bounded file reader of every input gpurt opens (scene, OBJ, MTL), with the one
/// rule for failures (docs/cli.md):
///  - the operating system refuses (open, fstat or read fails with an errno: missing file,
///    permission denied, symlink loop, I/O error): IoError "cannot open WHAT 'PATH': strerror"
///    or "cannot read WHAT 'PATH': strerror";
///  - gpurt refuses the input's kind, size or encoding (a folder, FIFO or device, too large,
///    UTF-16, a NUL byte, an overlong line): InputError "PATH[:LINE]: ...".
/// Reads go in chunks of k_read_chunk_bytes, asking the caller's cancel hook before each, so
/// that a signal stops a read of 1 GiB promptly; a cancelled read throws Cancelled.
/// Host-only; never prints.
#include "gpurt/error.hpp"

#include <algorithm>
#include <cerrno>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <functional>
#include <string>
#include <string_view>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace gpurt {

/// Size of one read(2) (and of one chunk handed to a parser): the cancel hook is asked
/// between chunks.
constexpr std::size_t k_read_chunk_bytes = std::size_t(1) << 20;  ///< 1 MiB
/// Most bytes read from a file whose fstat size is 0 but which has content (/proc, /sys):
/// no real input of gpurt lives there, and /proc/self/pagemap reads for ever.
constexpr std::size_t k_max_unsized_file_bytes = std::size_t(16) << 20;  ///< 16 MiB
/// Longest line of a scene, OBJ or MTL file: a longer one is not text gpurt can mean, and
/// parsers copy a line whole (tinyobjloader twice).
constexpr std::size_t k_max_line_bytes = std::size_t(1) << 20;  ///< 1 MiB

/// How a reader may be stopped from outside (a signal handler's flag, a GUI's button).
/// Library code knows no signals: it only asks `cancelled()` between chunks of work.
struct ReadControl {
    std::function<bool()> cancel;  ///< true: stop now (empty: never)
    bool cancelled() const { return cancel && cancel(); }
    /// Throws Cancelled when the hook says stop.
    void check() const {
        if (cancelled()) GPURT_THROW(Cancelled, "reading the input was cancelled");
    }
};

/// What a file is read as, for messages and bounds.
struct InputSpec {
    const char* what;       ///< "scene file", "mesh", "material library"
    std::size_t max_bytes;  ///< largest file accepted
    const char* size_noun;  ///< subject of the size message: "file", "mesh file", ...
    /// Lines end at \n only (scene files) or also at a lone \r (OBJ and MTL, as tinyobjloader
    /// reads them): how the read counts lines to refuse one longer than k_max_line_bytes
    /// as soon as it has been read, so that a 1 GiB one-line file fails after 1 MiB.
    bool cr_ends_line = false;
    /// A binary file (an image texture): no line is counted, so none is too long.
    bool binary = false;
};

namespace detail {

/// Counts lines and the length of the current one over the chunks of a read.
struct LineGuard {
    bool cr_ends_line;
    unsigned long long line = 1;
    std::size_t run = 0;
    bool after_cr = false;

    /// Throws InputError "PATH:LINE: line is longer than ..." once a line passes the limit.
    void feed(const char* p, std::size_t n, const std::string& path) {
        for (std::size_t i = 0; i < n; ++i) {
            const char c = p[i];
            if (c == '\n') {
                if (!after_cr) ++line;
                run = 0;
                after_cr = false;
            } else if (c == '\r' && cr_ends_line) {
                ++line;
                run = 0;
                after_cr = true;
            } else {
                after_cr = false;
                if (++run > k_max_line_bytes)
                    GPURT_THROW(InputError, path, static_cast<int>(std::min<unsigned long long>(line, 1u << 30)),
                                "line is longer than the limit of " + std::to_string(k_max_line_bytes) + " bytes");
            }
        }
    }
};

}  // namespace detail

/// Identity of an opened file (device and inode): two names of one file compare equal.
struct FileId {
    unsigned long long dev = 0, ino = 0;
    bool operator<(const FileId& o) const { return dev != o.dev ? dev < o.dev : ino < o.ino; }
    bool operator==(const FileId& o) const { return dev == o.dev && ino == o.ino; }
};

/// An input opened for reading: a regular file within its size limit.
class InputFile {
public:
    /// Opens `path` (O_NONBLOCK: a FIFO without a writer must not block the open) and
    /// checks its kind and size. Throws IoError or InputError by the rule above.
    InputFile(const std::string& path, const InputSpec& spec) : path_(path), spec_(spec) {
        fd_.fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
        if (fd_.fd < 0) os_failure("open");
        if (::fstat(fd_.fd, &st_) != 0) os_failure("open");
        const char* kind = nullptr;
        if (S_ISDIR(st_.st_mode)) {
            GPURT_THROW(InputError, path_, 0, std::string("cannot open ") + spec_.what + ": is a directory");
        } else if (S_ISFIFO(st_.st_mode)) {
            kind = "a FIFO, named pipe";
        } else if (S_ISCHR(st_.st_mode)) {
            kind = "a character device";
        } else if (S_ISBLK(st_.st_mode)) {
            kind = "a block device";
        } else if (S_ISSOCK(st_.st_mode)) {
            kind = "a socket";
        } else if (!S_ISREG(st_.st_mode)) {
            kind = "a special file";
        }
        if (kind)
            GPURT_THROW(InputError, path_, 0,
                        std::string("cannot open ") + spec_.what + ": not a regular file (" + kind + ")");
        if (static_cast<unsigned long long>(st_.st_size) > spec_.max_bytes)
            GPURT_THROW(InputError, path_, 0, too_big() + " (" + std::to_string(st_.st_size) + " bytes)");
    }
    InputFile(const InputFile&) = delete;
    InputFile& operator=(const InputFile&) = delete;

    FileId id() const {
        return {static_cast<unsigned long long>(st_.st_dev), static_cast<unsigned long long>(st_.st_ino)};
    }

    /// The whole file: at most max_bytes (k_max_unsized_file_bytes where fstat says 0 bytes),
    /// whatever the file does while it is read (grow, or never end), and no line longer than
    /// k_max_line_bytes (refused as soon as it is read). Memory: one allocation of the size
    /// fstat said, plus one byte, whose pages are touched only as the bytes arrive (a 1 GiB
    /// one-line file costs 1 MiB of them); a size-0 file grows geometrically.
    std::string read_all(const ReadControl& control = {}) {
        const bool sized = st_.st_size > 0;
        const std::size_t limit = sized ? spec_.max_bytes : std::min(spec_.max_bytes, k_max_unsized_file_bytes);
        std::string text;
        text.reserve(sized ? static_cast<std::size_t>(st_.st_size) + 1 : 65536);
        detail::LineGuard lines{spec_.cr_ends_line};
        std::size_t used = 0;
        while (true) {
            control.check();
            if (used == text.size()) {
                if (text.size() > limit) refuse_size(sized);
                // Within what was reserved first (no reallocation), then by chunks.
                const std::size_t room = text.capacity() - text.size();
                text.resize(text.size() + std::min({room > 0 ? room : k_read_chunk_bytes, k_read_chunk_bytes,
                                                    limit + 1 - text.size()}));
            }
            const ssize_t n = ::read(fd_.fd, &text[used], std::min(text.size() - used, k_read_chunk_bytes));
            if (n < 0) {
                if (errno == EINTR) continue;
                os_failure("read");
            }
            if (n == 0) break;
            if (!spec_.binary) lines.feed(&text[used], static_cast<std::size_t>(n), path_);
            used += static_cast<std::size_t>(n);
        }
        if (used > limit) refuse_size(sized);
        text.resize(used);
        return text;
    }

private:
    [[noreturn]] void os_failure(const char* verb) const {
        const int err = errno;
        GPURT_THROW(IoError,
                    std::string("cannot ") + verb + " " + spec_.what + " '" + path_ + "': " + std::strerror(err));
    }
    std::string too_big() const {
        return std::string(spec_.size_noun) + " is larger than the limit of " + std::to_string(spec_.max_bytes) +
               " bytes";
    }
    [[noreturn]] void refuse_size(bool sized) const {
        if (sized) GPURT_THROW(InputError, path_, 0, too_big());
        GPURT_THROW(InputError, path_, 0,
                    std::string(spec_.what) + " has no size (a /proc-like file) and more than " +
                        std::to_string(k_max_unsized_file_bytes) + " bytes: it is not a " + spec_.what);
    }

    /// A member, so that the descriptor is closed when the constructor throws too.
    struct Fd {
        int fd = -1;
        Fd() = default;
        Fd(const Fd&) = delete;
        Fd& operator=(const Fd&) = delete;
        ~Fd() {
            if (fd >= 0) ::close(fd);
        }
    };

    std::string path_;
    InputSpec spec_;
    Fd fd_;
    struct stat st_ {};
};

/// The whole of file `path` (InputFile's checks and read_all); `*id` gets its identity.
inline std::string read_input_file(const std::string& path, const InputSpec& spec, const ReadControl& control = {},
                                   FileId* id = nullptr) {
    InputFile f(path, spec);
    if (id) *id = f.id();
    return f.read_all(control);
}

namespace detail {

/// `s` as shown in a message: at most ~60 characters (never cutting a UTF-8 sequence),
/// control bytes as \xNN so that a binary file cannot garble a terminal.
inline std::string show_text(std::string_view s) {
    std::string out;
    std::size_t n = 0;
    for (char ch : s) {
        const unsigned char c = static_cast<unsigned char>(ch);
        if (n >= 60 && (c & 0xC0u) != 0x80u) {
            out += "...";
            break;
        }
        if (c < 0x20u || c == 0x7Fu) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\x%02X", static_cast<unsigned>(c));
            out += buf;
        } else {
            out += ch;
        }
        ++n;
    }
    return out;
}

}  // namespace detail

/// Refuses text that is UTF-16 (a byte-order mark FF FE or FE FF, or the NUL bytes every
/// other byte that UTF-16 makes of ASCII): InputError "PATH: WHAT is UTF-16 ...". A UTF-8
/// byte-order mark is left to the caller (each reader skips it).
inline void check_text_encoding(const std::string& text, const std::string& path, const char* what) {
    const auto u = [&](std::size_t i) { return static_cast<unsigned char>(text[i]); };
    const char* form = nullptr;
    if (text.size() >= 2 && u(0) == 0xFF && u(1) == 0xFE) form = "UTF-16 (little-endian byte-order mark FF FE)";
    if (text.size() >= 2 && u(0) == 0xFE && u(1) == 0xFF) form = "UTF-16 (big-endian byte-order mark FE FF)";
    if (!form && text.size() >= 2) {
        const std::size_t n = std::min<std::size_t>(text.size(), 64) & ~std::size_t(1);
        bool even_nul = true, odd_nul = true, even_set = true, odd_set = true;
        for (std::size_t i = 0; i < n; ++i) {
            const bool nul = u(i) == 0;
            if (i % 2 == 0) {
                even_nul = even_nul && nul;
                even_set = even_set && !nul;
            } else {
                odd_nul = odd_nul && nul;
                odd_set = odd_set && !nul;
            }
        }
        if (even_set && odd_nul) form = "UTF-16 (little-endian: every other byte is NUL)";
        if (even_nul && odd_set) form = "UTF-16 (big-endian: every other byte is NUL)";
    }
    if (form)
        GPURT_THROW(
            InputError, path, 0,
            std::string(what) + " is " + form + ": it must be UTF-8 or ASCII text (convert it, e.g. with iconv)");
}

}  // namespace gpurt
