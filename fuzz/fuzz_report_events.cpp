// The events file `proprio report --events` reads (report::readEventsFile): any bytes give
// events or a proprio::Error naming the file and line, never a crash, a hang or another
// exception. Input: the file's text.
#include <cstdint>

#include "fuzz_util.h"
#include "proprio/core/error.h"
#include "train/report/events_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = proprio::fuzz::scratch() / "events.jsonl";
  proprio::fuzz::writeFile(path, {reinterpret_cast<const char*>(data), size});
  for (const auto& names : {std::vector<std::string>{"rec"}, std::vector<std::string>{"a", "b"}}) {
    try {
      const auto events = proprio::report::readEventsFile(path.string(), names, 7);
      for (const auto& [name, list] : events)
        for (const auto& e : list)
          if (e.event.link < 0 || e.event.link > 7 || !(e.event.t_start == e.event.t_start))
            __builtin_trap();  // the checks let through what the report cannot draw
    } catch (const proprio::Error&) {
    }
  }
  return 0;
}
