#!/usr/bin/env python3
"""Load a recording (or simulate one), detect its collisions, localize them, and plot tau_ext
per joint with the thresholds and the detected events.

    PYTHONPATH=build/python python3 examples/python/detect_and_localize.py [RECORDING] \
        [--out tau_ext.png]

Without RECORDING it simulates 20 s of the iiwa 14 with mixed collisions.
"""

import argparse

import matplotlib

matplotlib.use("Agg")  # write a file; no display needed
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import proprio  # noqa: E402


def load(path):
    if path:
        return proprio.Recording.load(path)
    model = proprio.RobotModel.load("iiwa14")
    return proprio.simulate(model, scenario="mixed", duration_s=20.0, seed=3)


def plot(rec, result, out):
    n = rec.meta["joints"]
    fig, axes = plt.subplots(n, 1, sharex=True, figsize=(10, 1.4 * n))
    for j, ax in enumerate(axes):
        ax.plot(rec.t, result.tau_ext[:, j], lw=0.7, label="tau_ext")
        ax.plot(rec.t, result.thresholds[:, j], "r--", lw=0.7, label="threshold")
        ax.plot(rec.t, -result.thresholds[:, j], "r--", lw=0.7)
        for e in result.events:
            end = e.t_end if not e.ongoing else rec.t[-1]
            ax.axvspan(e.t_start, end, color="orange", alpha=0.3)
        ax.set_ylabel("joint %d\nN*m" % (j + 1))
    axes[0].legend(loc="upper right", fontsize="small")
    axes[-1].set_xlabel("t, s")
    fig.suptitle("%s: %d events" % (rec.meta.get("scenario") or "recording", len(result.events)))
    fig.tight_layout()
    fig.savefig(out, dpi=100)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("recording", nargs="?", help="a recording directory")
    parser.add_argument("--out", default="tau_ext.png", help="the figure to write")
    args = parser.parse_args()
    rec = load(args.recording)
    result = proprio.detect(rec)
    localized = proprio.localize(rec)
    for event, est in zip(localized.events, localized.estimates):
        where = ("link %d at (%.3f, %.3f, %.3f) m, |F| = %.1f N"
                 % ((est.link,) + tuple(est.point) + (np.linalg.norm(est.force),))
                 if est.valid else "no estimate")
        print("t = %7.3f s  event %d: %s" % (event.t_start, event.id, where))
    if rec.truth is not None:
        figures = proprio.evaluate_detection(rec, result)
        print("detected %d of %d contacts, %d false alarms; link right %d of %d"
              % (figures["detected_truth_events"], figures["truth_events"],
                 figures["false_alarms"], localized.figures["link_right"],
                 localized.figures["evaluated"]))
    plot(rec, result, args.out)
    print("wrote", args.out)


if __name__ == "__main__":
    main()
