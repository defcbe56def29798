// Example: proprio in a 1 kHz control loop, in the style of libfranka's Robot::control and
// KUKA FRI: the robot calls a function once per cycle with its state and takes the command it
// returns. Everything that decides runs in that function (CollisionPipeline::update: no
// allocation, no lock, no I/O); the events leave the loop through a lock-free queue to a second
// thread, which prints them as JSON Lines. Nothing in the loop waits for that thread.
//
// Here the "robot" replays a synthetic iiwa 14 sequence at real time (sleep_until a 1 ms grid);
// on a real arm its control() would be libfranka's or FRI's, and the state its measured q, dq
// and link-side joint torques.
//   example_control_loop [SECONDS]
#include <proprio/pipeline/pipeline.h>
#include <proprio/pipeline/spsc_queue.h>
#include <proprio/sim/synthetic.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <thread>

namespace {

using Clock = std::chrono::steady_clock;

// What the callback returns: the joint position to command, or the reaction's.
struct Command {
  proprio::JointVector q;
  bool reacting = false;
};

// A robot that calls `callback` every millisecond with its state (the recording's samples).
class PlaybackRobot {
 public:
  explicit PlaybackRobot(const proprio::Recording& rec) : rec_(rec) {}
  // The longest time the callback took, µs.
  double control(const std::function<Command(const proprio::Sample&)>& callback) {
    double worst_us = 0.0;
    Clock::time_point next = Clock::now();
    for (const proprio::Sample& s : rec_.samples) {
      next += std::chrono::microseconds(1000);
      std::this_thread::sleep_until(next);
      const Clock::time_point t0 = Clock::now();
      const Command c = callback(s);
      worst_us =
          std::max(worst_us, std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
      (void)c;  // a real robot would send c.q to its joints here
    }
    return worst_us;
  }

 private:
  const proprio::Recording& rec_;
};

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 6.0;
  const proprio::RobotModel model = proprio::RobotModel::load("iiwa14");
  proprio::SyntheticOptions sequence;
  sequence.duration_s = seconds > 0.0 ? seconds : 6.0;
  sequence.push_interval_s = 1.5;
  sequence.seed = 4;
  const proprio::Recording rec = proprio::makeSyntheticRecording(model, "iiwa14", sequence);

  // Constructed once, before the loop: everything is allocated here.
  proprio::PipelineOptions options;  // momentum observer, paper thresholds, surface localizer
  options.react = true;
  options.reaction.strategy = proprio::ReactionStrategy::kReflex;
  proprio::CollisionPipeline pipeline(model, options);
  static proprio::SpscQueue<proprio::CollisionEvent, 256> events;  // a few hundred kB: static

  std::atomic<bool> done{false};
  int printed = 0;
  std::thread logger([&] {
    proprio::CollisionEvent e;
    for (;;) {
      const bool last = done.load();
      while (events.pop(e)) {
        std::printf("%s\n", pipeline.toJson(e).c_str());
        ++printed;
      }
      if (last) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });

  PlaybackRobot robot(rec);
  const double worst_us = robot.control([&](const proprio::Sample& s) {
    const proprio::PipelineOutput& out = pipeline.update(s);
    if (out.collision) events.push(*out.collision);
    return out.reacting ? Command{out.reaction->q_ref, true} : Command{s.q, false};
  });
  done = true;
  logger.join();
  std::fprintf(stderr,
               "control_loop: %zu cycles at 1 kHz, %d event messages, %zu dropped, slowest "
               "cycle %.0f us\n",
               rec.samples.size(), printed, events.dropped(), worst_us);
  return printed > 0 && events.dropped() == 0 ? 0 : 1;
}
