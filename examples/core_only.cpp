// Example: a program that links proprio::core alone (no NLopt, no OpenCV, no simulator), as a
// controller embedding the monitor would. The "robot" holds a pose: its torque sensors read the
// gravity torque plus a little noise, and from t = 1.0 to 1.3 s someone pushes link 4 with
// 40 N; the monitor must report one collision there.
#include <proprio/core/dynamics.h>
#include <proprio/core/monitor.h>

#include <cmath>
#include <cstdio>
#include <random>

int main() {
  const proprio::RobotModel model = proprio::RobotModel::load("iiwa14");
  proprio::CollisionMonitor monitor(model);  // momentum observer, the paper's thresholds
  proprio::Dynamics dyn(model);

  proprio::Sample s = proprio::Sample::zeros(model.dof());
  s.q << 0.0, 0.5, 0.0, -1.2, 0.0, 0.8, 0.0;
  proprio::JointVector gravity;
  dyn.updateKinematics(s.q);
  dyn.gravity(gravity);
  proprio::PointJacobian J;
  dyn.pointJacobian(4, Eigen::Vector3d(0.07, 0.0, 0.1), J);  // a point on link 4
  const Eigen::Vector3d push(40.0, 0.0, 0.0);                // N, on the robot, base frame

  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0.0, 0.02);
  int events = 0, link = 0;
  for (int i = 0; i < 2000; ++i) {  // 2 s at 1 kHz
    s.t = 1e-3 * i;
    // At rest: τ = g(q) − τ_ext with τ_ext = Jᵀ F (docs/design/estimators.md's convention).
    s.tau = gravity;
    if (s.t >= 1.0 && s.t < 1.3) s.tau -= J.transpose() * push;
    for (int j = 0; j < model.dof(); ++j) s.tau[j] += noise(rng);
    const proprio::MonitorOutput& out = monitor.update(s);
    if (out.detection.transition == proprio::Transition::kStarted) {
      ++events;
      std::printf("t = %.3f s: collision (link %d so far)\n", s.t, out.event->link);
    } else if (out.detection.transition == proprio::Transition::kEnded) {
      link = out.event->link;  // the most distal joint that went over its threshold
      std::printf("t = %.3f s: over; link %d, peak |tau_ext,4| %.1f N*m\n", s.t, link,
                  std::abs(out.event->peak_tau_ext[3]));
    }
  }
  std::printf("%d collision(s)\n", events);
  return events == 1 && link == 4 ? 0 : 1;
}
