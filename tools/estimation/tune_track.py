#!/usr/bin/env python3
"""Held-out tuning of the deck tracker on the default scenario (docs/estimation.md "Tuning").

Seeded and reproducible; tunes on seeds OTHER than the default scenario's (seed 1), so no figure of
the default scenario is tuned to pass.

  tools/estimation/tune_track.py make  [--seeds 2,3,4,5,6,7,8]   # render + detect once per seed
  tools/estimation/tune_track.py sweep [--seeds ...] --model harmonic --set 'filter.gate_probability=0.999,0.999999'

`make` runs `shipland track --scenario data/estimation/default_scenario.yaml --seed S` into
out/tune/seedS (measurements.csv keeps the detector's full covariance, so replays are exact) and
writes out/tune/replay.yaml: the scenario's tracker settings with the motion prior and the fitted
oscillators that the scenario derived from the sea state (the same for every seed: the calibration
realisation has its own seed). `sweep` replays every seed with `shipland track --measurements` for
each value of one or more settings (section.key=v1,v2,...; a list value in brackets) and prints,
per setting, the estimate RMSE / measurement RMSE per DOF pooled over the seeds (all rows, rows with
a fused detection, tracking rows), the worst seed, NEES, NIS, rejections and the prediction RMSE.
Only the Python standard library is used.
"""
import argparse, itertools, json, math, os, subprocess, sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BIN = os.path.join(ROOT, "build", "apps", "shipland", "shipland")
OUT = os.path.join(ROOT, "out", "tune")
DOFS = ["x", "y", "z", "roll", "pitch", "yaw"]


def replay_yaml(summary, scenario_yaml):
    """Tracker sections of the scenario plus the prior and oscillators it derived (as YAML text)."""
    lines = []
    mp = summary["motion_prior"]
    lines.append("motion:")
    lines.append("  sigma: %s" % json.dumps(mp["sigma"]))
    lines.append("  peak_frequency_hz: %r" % mp["peak_frequency_hz"])
    lines.append("  peak_frequency_hz_dof: %s" % json.dumps(mp["peak_frequency_hz_dof"]))
    lines.append("poly5:")
    lines.append("  frequency_hz: %s" % json.dumps(summary["poly5_frequency_hz"]))
    osc = summary["harmonic_oscillators"]
    lines.append("harmonic:")
    for key, name in (("frequencies_hz", "frequency_hz"), ("damping_ratios", "damping_ratio"),
                      ("variance_shares", "variance_share")):
        lines.append("  %s:" % key)
        for d in DOFS:
            lines.append("    %s: %s" % (d, json.dumps(osc[d][name])))
    # The scenario's own tracker sections (everything after the scenario: block).
    text = open(scenario_yaml).read().split("\n")
    keep, inside = [], False
    for ln in text:
        if ln.startswith("scenario:"):
            inside = True
            continue
        if inside and (ln.startswith(" ") or not ln.strip() or ln.lstrip().startswith("#")):
            continue
        inside = False
        keep.append(ln)
    return "\n".join(keep) + "\n" + "\n".join(lines) + "\n"


def make(seeds):
    scen = os.path.join(ROOT, "data", "estimation", "default_scenario.yaml")
    for s in seeds:
        out = os.path.join(OUT, "seed%d" % s)
        subprocess.run([BIN, "track", "--scenario", scen, "--seed", str(s), "--out", out, "--no-plots", "--quiet"],
                       check=True)
    summary = json.load(open(os.path.join(OUT, "seed%d" % seeds[0], "summary.json")))
    open(os.path.join(OUT, "replay.yaml"), "w").write(replay_yaml(summary, scen))


def merge(base, settings):
    """Sets section.key = value in the YAML text (an existing section.key is removed first, since the
    strict reader rejects a key given twice)."""
    out = base.split("\n")
    for path, value in settings:
        parts = path.split(".")
        sec, key = parts[0], parts[1]
        res, in_sec = [], False
        for ln in out:
            if not ln.startswith(" ") and ln.strip():
                in_sec = ln.startswith(sec + ":")
            if in_sec and ln.startswith("  " + key + ":"):
                continue
            res.append(ln)
        out = res
        # insert under the section (create it if missing)
        idx = next((i for i, ln in enumerate(out) if ln.startswith(sec + ":")), None)
        if idx is None:
            out += [sec + ":"]
            idx = len(out) - 1
        out.insert(idx + 1, "  %s: %s" % (key, value))
    return "\n".join(out) + "\n"


def sweep(seeds, model, sets):
    base = open(os.path.join(OUT, "replay.yaml")).read()
    base = "\n".join(ln for ln in base.split("\n") if not ln.startswith("model:")) + "model: %s\n" % model
    names = [s.split("=")[0] for s in sets]
    values = [s.split("=", 1)[1].split(";") if s.split("=", 1)[1].startswith("[") else s.split("=", 1)[1].split(",")
              for s in sets]
    for combo in itertools.product(*values):
        cfg = merge(base, list(zip(names, combo)))
        path = os.path.join(OUT, "sweep.yaml")
        open(path, "w").write(cfg)
        res = []
        for s in seeds:
            out = os.path.join(OUT, "replay%d" % s)
            subprocess.run([BIN, "track", "--measurements", os.path.join(OUT, "seed%d" % s, "measurements.csv"),
                            "--config", path, "--out", out, "--no-plots", "--quiet"], check=True)
            res.append(json.load(open(os.path.join(out, "summary.json")))["both_models"][model])
        report(res, ", ".join("%s=%s" % nc for nc in zip(names, combo)))


def pooled(res, key):
    return [math.sqrt(sum(r["rmse"][d][key] ** 2 for r in res) / sum(r["rmse"][d]["measurement"] ** 2 for r in res))
            for d in DOFS]


def report(res, label):
    f = lambda v: " ".join("%.2f" % x for x in v)
    worst = [max(r["rmse"][d]["estimate"] / r["rmse"][d]["measurement"] for r in res) for d in DOFS]
    pz = [1000 * math.sqrt(sum(r["prediction_rmse"]["z"][h] ** 2 for r in res) / len(res)) for h in range(4)]
    pp = [180 / math.pi * math.sqrt(sum(r["prediction_rmse"]["pitch"][h] ** 2 for r in res) / len(res))
          for h in range(4)]
    print("%s\n  estimate/measurement RMSE (x y z roll pitch yaw): all %s | fused rows %s | tracking rows %s | worst "
          "seed (all) %s | posterior at detections %s\n  NEES %.2f NIS %.2f rejected %d restarts %d | prediction z %s mm, pitch %s deg at 1/2/5/10 s"
          % (label, f(pooled(res, "estimate")), f(pooled(res, "estimate_at_fused_rows")),
             f(pooled(res, "estimate_at_tracking_rows")), f(worst), f(pooled(res, "posterior_at_detections")),
             sum(r["nees_mean"] for r in res) / len(res), sum(r["nis_mean"] for r in res) / len(res),
             sum(r["counts"]["rejected_outlier"] for r in res), sum(r["counts"]["reinitialized"] for r in res),
             " / ".join("%.1f" % v for v in pz), " / ".join("%.2f" % v for v in pp)), flush=True)


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("what", choices=["make", "sweep"])
    ap.add_argument("--seeds", default="2,3,4,5,6,7,8")
    ap.add_argument("--model", default="harmonic", choices=["harmonic", "poly5"])
    ap.add_argument("--set", action="append", default=[], help="section.key=v1,v2 (or [list];[list])")
    a = ap.parse_args()
    seeds = [int(s) for s in a.seeds.split(",")]
    if 1 in seeds:
        sys.exit("tune_track.py: seed 1 is the default scenario's seed; tune on other seeds")
    os.makedirs(OUT, exist_ok=True)
    make(seeds) if a.what == "make" else sweep(seeds, a.model, a.set)
