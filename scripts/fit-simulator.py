#!/usr/bin/python3
"""Refits cacc-simulate's sensing model (cacc::sim::SensorModel) to a thesis-format dataset.

    /usr/bin/python3 scripts/fit-simulator.py DATASET --out sensor.json [--logs 8] [--passes 3]
        [--extended] [--simulate build/bin/cacc-simulate]

The simulator stays a parametric physical model: this script only chooses the centres of the
ranges its logs draw from (bias, sensor and output noise, observer gain, the joint's resonance and
damping, the wiping friction's stick-slip and vibration), by a coordinate search on the log of
each value that minimises, summed over the three classes, the quantile distance between the
profiles of simulated and real windows (scripts/simulator_realism.py: per bin, the 10/25/50/75/90 %
quantiles of the colour index). Each candidate is simulated with the same seeds, so the search is
deterministic. It writes the JSON `cacc-simulate --sensor-params` reads; docs/simulator.md says
which values were copied into SensorModel's defaults and how they were measured. The dataset's
windows are only compared against, never copied: no real spectrum reaches the simulator.
"""
import argparse
import json
import math
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import simulator_realism as sr  # noqa: E402

# name, initial centre, range half-width factor (lo = c / w, hi = c * w; 0: a scalar), bounds
# (physically plausible values for a torque-controlled arm).
PARAMS = [
    ("bias", 0.18, 3.0, (0.05, 10)),
    ("sensor_noise", 1e-4, 3.0, (1e-6, 0.1)),
    ("output_noise", 3e-4, 3.0, (1e-6, 0.03)),
    ("gain", 700.0, 1.4, (10, 2000)),
    ("stick_slip", 0.7, 0, (0.01, 5)),
    ("contact_vibration", 0.2, 0, (1e-3, 1)),
    ("contact_scale", 0.21, 0, (0.01, 2)),
    ("collision_scale", 0.125, 0, (0.01, 2)),
    ("impact_chatter", 1.0, 0, (0.01, 3)),
    ("joint_resonance_hz", 60.0, 1.5, (5, 300)),
    ("joint_damping", 0.17, 1.7, (0.03, 0.7)),
]
# --extended also searches the fluctuations' bandwidths (the shipped model's are white, 0, which a
# search on logarithms cannot leave, so it starts near white), the impact's duration and shape and
# the wiping noise (off in the shipped model: it starts at the value the measure chose alone).
SHAPE_PARAMS = [
    ("chatter_hz", 300.0, 0, (1, 1000)),
    ("vibration_hz", 300.0, 0, (0.5, 1000)),
    ("impact_duration_scale", 1.0, 0, (0.1, 3)),
    ("impact_exponent", 1.5, 0, (0.3, 3)),
    ("wipe_noise", 0.0125, 0, (1e-4, 0.3)),
]


def as_json(params, values):
    out = {}
    for (name, _, width, _), v in zip(params, values):
        out[name] = [v / width, v * width] if width else v
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dataset")
    ap.add_argument("--out", required=True, help="JSON for cacc-simulate --sensor-params")
    ap.add_argument("--logs", type=int, default=8)
    ap.add_argument("--passes", type=int, default=3)
    ap.add_argument("--extended", action="store_true",
                    help="add the windows' roughness to the measure and search the impact's "
                         "shape, the fluctuations' bandwidths and the wiping noise too "
                         "(docs/simulator.md: it lowers the measure, and the image model trained "
                         "on its result scores worse)")
    ap.add_argument("--simulate", default=os.path.join(os.path.dirname(__file__), "..", "build",
                                                       "bin", "cacc-simulate"))
    a = ap.parse_args()
    if not os.access(a.simulate, os.X_OK):
        sys.exit(f"fit-simulator: error: {a.simulate}: not an executable (--simulate)")
    out_dir = os.path.dirname(os.path.abspath(a.out))
    if not os.path.isdir(out_dir) or not os.access(out_dir, os.W_OK):
        sys.exit(f"fit-simulator: error: {a.out}: cannot write there (--out)")
    rp, rc, _, _ = sr.read_thesis_dataset(a.dataset)
    real = [rp[rc == c] for c in range(3)]
    seeds = range(2001, 2001 + a.logs)  # not the report's seeds (1001..)
    params = PARAMS + (SHAPE_PARAMS if a.extended else [])

    cache = {}

    def loss(values):
        key = tuple(round(math.log(v), 6) for v in values)
        if key in cache:
            return cache[key]
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "p.json")
            with open(path, "w") as f:
                json.dump(as_json(params, values), f)
            paths = sr.simulate_logs(a.simulate, seeds, tmp, "calibrated", path)
            sp, sc, _ = sr.simulated_profiles(paths)
        parts = [sr.quantile_loss(real[c], sp[sc == c]) +
                 (sr.roughness_loss(real[c], sp[sc == c]) if a.extended else 0)
                 if (sc == c).any() else 1.0 for c in range(3)]
        cache[key] = (sum(parts), parts)
        return cache[key]

    values = [p[1] for p in params]
    best, parts = loss(values)
    print(f"start: loss {best:.4f} ({' '.join(f'{x:.4f}' for x in parts)})", flush=True)
    step = 2.0
    for it in range(a.passes):
        for i, (name, _, _, (lo, hi)) in enumerate(params):
            for factor in (step, 1 / step):
                while True:
                    trial = list(values)
                    trial[i] = min(max(values[i] * factor, lo), hi)
                    if trial[i] == values[i]:
                        break
                    l, p = loss(trial)
                    if l < best - 1e-5:
                        values, best, parts = trial, l, p
                        print(f"pass {it + 1}: {name} = {values[i]:.4g}: loss {best:.4f} "
                              f"({' '.join(f'{x:.4f}' for x in parts)})", flush=True)
                    else:
                        break
        step = math.sqrt(step)
    result = as_json(params, values)
    result["_fit"] = {"dataset": os.path.abspath(a.dataset), "seeds": [seeds[0], seeds[-1]],
                      "loss": best, "per_class": parts,
                      "measure": "sum over classes of the mean |quantile difference| of the "
                                 "profile's colour index (10/25/50/75/90 %)" +
                                 (" and of the windows' roughness (the same quantiles)"
                                  if a.extended else "") + ", colour range units"}
    with open(a.out + ".tmp", "w") as f:
        json.dump(result, f, indent=1)
    os.replace(a.out + ".tmp", a.out)
    print(f"wrote {a.out}: loss {best:.4f}")


if __name__ == "__main__":
    main()
