// Small helpers over idlc's C types: a sequence that views memory the caller owns (nothing is
// copied or freed), a string field that views a std::string.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace proprio::ros2 {

/// Points a dds_sequence_* at `n` elements at `data`, owned by the caller.
template <typename Seq, typename T>
void view(Seq& seq, T* data, size_t n) {
  seq._maximum = static_cast<std::uint32_t>(n);
  seq._length = static_cast<std::uint32_t>(n);
  seq._buffer = data;
  seq._release = false;
}

/// A string field that views `s` (which must outlive the write).
inline char* view(std::string& s) { return s.data(); }

}  // namespace proprio::ros2
