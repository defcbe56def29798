// Example: the streaming API in a control loop. A user's program, built against proprio::core
// (and proprio::sim for its data) like any other: construct once, update() per sample, react to
// events.
//
// Here the "robot" is the built-in synthetic sequence; on a real arm the loop body would read
// the joint encoders and torque sensors instead.
#include <proprio/core/monitor.h>
#include <proprio/sim/synthetic.h>

#include <cstdio>

int main() {
  const proprio::RobotModel model = proprio::RobotModel::load("iiwa14");
  proprio::MonitorOptions options;  // momentum observer, the paper's thresholds
  proprio::CollisionMonitor monitor(model, options);

  proprio::SyntheticOptions sequence;
  sequence.duration_s = 15.0;
  sequence.seed = 2;
  const proprio::Recording robot = proprio::makeSyntheticRecording(model, "iiwa14", sequence);

  int events = 0;
  for (const proprio::Sample& sample : robot.samples) {  // 1 kHz
    const proprio::MonitorOutput& out = monitor.update(sample);
    if (out.status != proprio::Status::kOk && out.status != proprio::Status::kWarmingUp) {
      std::printf("sample at t = %.3f rejected: %s\n", sample.t, proprio::toString(out.status));
      continue;
    }
    if (out.detection.transition == proprio::Transition::kStarted) {
      ++events;
      std::printf("t = %.3f s: collision on link %d (started %.3f s)\n", sample.t, out.event->link,
                  out.event->t_start);
    } else if (out.detection.transition == proprio::Transition::kEnded) {
      std::printf("t = %.3f s: contact over after %.2f s\n", sample.t,
                  out.event->duration(out.event->t_end));
    }
  }
  std::printf("%d collisions\n", events);
  return events > 0 ? 0 : 1;
}
