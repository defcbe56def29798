// One writer for every output file: nothing half-written, nothing destroyed.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace proprio {

/// Writes one output file so that a reader sees either the old file or the whole new one.
///
/// A regular (or new) target is written to a temporary file beside it (".NAME.tmp.XXXXXX"),
/// every write checked, then fsync'd and renamed over the target by commit(); a symbolic link is
/// followed, so the file it points to is replaced and the link stays. A FIFO or a character
/// device (a terminal, /dev/stdout, /dev/null) is written through, without a temporary file. A
/// directory, or a non-regular target for a writer that needs a seekable file, is refused.
/// Until commit() succeeds the target is untouched; the destructor of an uncommitted file, and
/// every failure, removes the temporary file.
class AtomicFile {
 public:
  enum class Target {
    kAny,      ///< regular files, FIFOs and character devices
    kRegular,  ///< regular files only (writers that seek, e.g. rosbag)
  };
  /// Opens the temporary file (creating missing parent directories).
  /// @param path the target file
  /// @param target which kinds of target are allowed
  /// @throws proprio::Error naming the path when the target is a directory, refused by `target`,
  ///   or cannot be created
  explicit AtomicFile(const std::string& path, Target target = Target::kAny);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  /// Appends bytes (buffered).
  /// @param bytes what to append
  /// @throws proprio::Error naming the target and the system's reason on a failed write (a full
  ///   disk, a file size limit, a closed pipe)
  void write(std::string_view bytes);
  /// Flushes, fsyncs and renames onto the target.
  /// @throws proprio::Error on any failure (the target is then untouched and the temporary file
  ///   removed)
  void commit();

  /// For writers that open a path themselves: they write there, then call commit().
  /// @return the file being written: the temporary file, or the target itself when written
  ///   through
  const std::string& writingPath() const { return writing_; }
  /// @return the path given
  const std::string& target() const { return target_; }

 private:
  void flush();
  void discard() noexcept;

  std::string target_;   // the path given, for messages
  std::string final_;    // the regular file renamed onto (the link's target for a link)
  std::string writing_;  // temporary file, or the target when written through
  int fd_ = -1;
  bool through_ = false;
  bool done_ = false;
  std::string buffer_;
};

/// Writes text to path through an AtomicFile.
/// @param path the target file
/// @param text its whole content
/// @throws proprio::Error naming the path on any failure (the target is then untouched)
void writeFileAtomically(const std::string& path, std::string_view text);

/// Refuses an output that would overwrite an input: `output` is one of `inputs` (the same
/// file, by device and inode where both exist, else by normalized path) or lies in one of the
/// input directories as one of the files a recording consists of.
/// @param option the option that gave the output, for the message ("--out")
/// @param output the output path ("" passes)
/// @param inputs the input files and recording directories
/// @throws proprio::Error naming the option and both paths
void refuseInputAsOutput(const std::string& option, const std::string& output,
                         const std::vector<std::string>& inputs);

}  // namespace proprio
