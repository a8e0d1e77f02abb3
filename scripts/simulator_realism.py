#!/usr/bin/python3
"""How far cacc-simulate's logs are from a real robot's, measured on a thesis-format dataset.

    /usr/bin/python3 scripts/simulator_realism.py DATASET [--logs 24] [--sensor calibrated|legacy]
        [--sensor-params P.json] [--simulate build/bin/cacc-simulate] [--json OUT.json]

Both sides are reduced to the same thing, the spectrum profile a thesis image shows (the colour
index, 0-255, of each of the 129 FFT bins; docs/dataset-format.md): real images are read back
through viridis, simulated logs are cut into the thesis's windows (100 ms, centred on the decision
point, a collision's window only on the joints its link loads) and computed the way matplotlib's
specgram draws them. Per class it prints

  - the profile distance: mean over bins of |mean_sim - mean_real| and of |sd_sim - sd_real|,
    in units of the colour range (0..1);
  - a two-sample test: classifiers trained to tell real from simulated windows of that class,
    scored by ROC AUC over grouped folds (a real event, on all its joints, or a simulated log is
    never split): 0.5 means they cannot tell the two apart, 1.0 that they always can;
  - the spectrum's roughness, real and simulated: the median step between adjacent bins at
    62-250 Hz.

Needs numpy, h5py, matplotlib (its viridis and PNG reader) and scikit-learn: Debian's
python3-numpy python3-h5py python3-matplotlib python3-sklearn. The simulator itself never reads
the dataset; this script only compares. scripts/fit-simulator.py uses the same measures to refit
the sensing model's parameters.
"""
import argparse
import functools
import json
import os
import re
import subprocess
import sys
import tempfile

import numpy as np

CLASSES = ("No Contact", "Contact", "Collision")
BINS = 129
EVENT_GAP_MS = 300  # windows of one class and recording closer than this belong to one event


# --- the thesis image's profile --------------------------------------------------------------

def _bin_rows():
    """Pixel row showing each bin (cacc/dsp/thesis_image.hpp: row r shows 128 - floor(r 129/421
    + 0.462)); the last row of each bin."""
    rows = np.arange(420)
    rb = 128 - np.floor(rows * 129 / 421 + 0.462).astype(int)
    return np.array([np.where(rb == k)[0][-1] for k in range(BINS)])


def _viridis_keys():
    """viridis' 256 colours, each as one integer 0xRRGGBB."""
    import matplotlib
    lut = matplotlib.colormaps["viridis"](range(256), bytes=True)[:, :3].astype(np.int64)
    return (lut[:, 0] << 16) | (lut[:, 1] << 8) | lut[:, 2]


def _viridis_index():
    table = {}
    for i, k in enumerate(_viridis_keys()):
        table.setdefault(int(k), i)  # entries 104/105 and 137/138 share a colour: the lower one
    return table


def read_thesis_dataset(root):
    """Profiles (n x 129 colour indices), classes, joints and event ids of a thesis-format
    dataset's Train images. An event is one class's windows of one recording, on every joint,
    with no gap of more than `EVENT_GAP_MS` between consecutive ones: the joints of one event
    saw the same physical event, as a simulated log's joints do, so neither is split by a fold."""
    import matplotlib.image as mpimg
    rows, table = _bin_rows(), _viridis_index()
    pat = re.compile(r"window_tau_ext_(\d+)_spec_(\d+)(?:_(\d+))?\.png$")
    items = []
    for c in range(3):
        d = os.path.join(root, "Train", str(c))
        if not os.path.isdir(d):
            sys.exit(f"simulator_realism: error: {d}: no such directory (a thesis-format dataset "
                     "has Train/0, Train/1, Train/2)")
        for name in sorted(os.listdir(d)):
            m = pat.match(name)
            if not m:
                continue
            img = mpimg.imread(os.path.join(d, name))
            px = (np.asarray(img)[rows, 0, :3] * 255 + 0.5).astype(np.int64)
            key = (px[:, 0] << 16) | (px[:, 1] << 8) | px[:, 2]
            try:
                prof = [table[int(k)] for k in key]
            except KeyError:
                sys.exit(f"simulator_realism: error: {os.path.join(d, name)}: not a viridis "
                         "spectrogram image")
            items.append((c, int(m.group(1)), int(m.group(2)), int(m.group(3) or 0), prof))
    if not items:
        sys.exit(f"simulator_realism: error: {root}: no thesis images")
    items.sort(key=lambda t: (t[0], t[3], t[2], t[1]))  # class, recording, time, joint
    cls = np.array([t[0] for t in items])
    joint = np.array([t[1] for t in items])
    ms = np.array([t[2] for t in items])
    rec = np.array([t[3] for t in items])
    event = np.zeros(len(items), dtype=np.int64)
    for i in range(1, len(items)):
        same = cls[i] == cls[i - 1] and rec[i] == rec[i - 1]
        event[i] = event[i - 1] + (0 if same and ms[i] - ms[i - 1] <= EVENT_GAP_MS else 1)
    return np.array([t[4] for t in items], dtype=np.float64), cls, joint, event


@functools.cache
def _read_back():
    """The colour index a reader of the image gets back for each index drawn: viridis gives two
    pairs of indices one colour (104/105, 137/138), so an image never shows 105 or 138, and a
    profile computed from a log must not either (a two-sample test would tell them apart by it)."""
    table = _viridis_index()
    return np.array([table[int(k)] for k in _viridis_keys()], dtype=np.float64)


def profiles(windows):
    """matplotlib specgram's image of each 100-sample window (NFFT 256, zero-padded, Hann, no
    detrend, per-image colour limits), as the colour indices its image shows (cacc/dsp/psd.hpp,
    thesis_image.hpp)."""
    x = np.zeros((len(windows), 256))
    x[:, : windows.shape[1]] = windows
    x *= np.hanning(256)
    p = np.abs(np.fft.rfft(x, axis=1)) ** 2
    p[:, 1:-1] *= 2
    z = 10 * np.log10(np.maximum(p, 1e-300))
    lo, hi = z.min(1, keepdims=True), z.max(1, keepdims=True)
    rng = np.where(hi > lo, hi - lo, 1)
    drawn = np.clip(np.floor((z - lo) / rng * 256), 0, 255).astype(np.int64)
    return _read_back()[drawn]


# --- simulated windows -----------------------------------------------------------------------

def simulate_logs(simulate, seeds, workdir, sensor="calibrated", sensor_params=None):
    paths = []
    for s in seeds:
        out = os.path.join(workdir, f"sim{s}.h5")
        cmd = [simulate, "--seed", str(s), "--out", out, "--sensor", sensor]
        if sensor_params:
            cmd += ["--sensor-params", sensor_params]
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        paths.append(out)
    return paths


def log_windows(path, stride=(20, 20, 1), lead=50, length=100):
    """The thesis's windows of one simulated log: (windows, classes, joints). Labels are the
    centre sample's; an event's windows only on the joints that feel it (/joint_label; without
    it, a collision's on the joints up to its link)."""
    import h5py
    with h5py.File(path, "r") as f:
        tau = f["tau_ext"][:]
        label = f["label"][:].astype(int)
        joint_label = f["joint_label"][:].astype(int) if "joint_label" in f else None
        events = f["events"][:] if "events" in f else []
    label = np.where(label == 3, 2, label)
    link_at = np.full(len(label), -1)
    for e in events:
        if int(e["class"]) == 2:
            link_at[int(e["start_ms"]) : int(e["end_ms"])] = int(e["link"])
    ms = np.arange(lead, len(label) - length + lead + 1)
    c = label[ms]
    ms, c = ms[ms % np.array(stride)[c] == 0], c[ms % np.array(stride)[c] == 0]
    X, Y, J = [], [], []
    for j in range(tau.shape[1]):
        if joint_label is not None:  # cacc-dataset --label-by-joint: the joints that feel it
            y = np.where(joint_label[ms, j] == 3, 2, joint_label[ms, j])
            keep = ~((y == 0) & (c != 0))
            c_j = np.where(keep, y, c)
        else:  # --label-by-link's rule
            keep = ~((c == 2) & (link_at[ms] >= 0) & (j > link_at[ms]))
        idx = ms[keep][:, None] - lead + np.arange(length)[None, :]
        X.append(tau[idx, j])
        Y.append((c_j if joint_label is not None else c)[keep])
        J.append(np.full(int(keep.sum()), j))
    return np.concatenate(X), np.concatenate(Y), np.concatenate(J)


def simulated_profiles(paths):
    P, C, G = [], [], []
    for g, p in enumerate(paths):
        X, Y, _ = log_windows(p)
        P.append(profiles(X))
        C.append(Y)
        G.append(np.full(len(Y), g))
    return np.concatenate(P), np.concatenate(C), np.concatenate(G)


# --- the measures ----------------------------------------------------------------------------

def distance(real, sim):
    """(mean-profile distance, spread distance), colour range units."""
    return (float(np.abs(real.mean(0) - sim.mean(0)).mean() / 255),
            float(np.abs(real.std(0) - sim.std(0)).mean() / 255))


def quantile_loss(real, sim, qs=(0.1, 0.25, 0.5, 0.75, 0.9)):
    """Mean |quantile_sim - quantile_real| over bins and quantiles (colour range units)."""
    return float(np.abs(np.quantile(real, qs, axis=0) - np.quantile(sim, qs, axis=0)).mean() / 255)


def window_roughness(profiles, lo=16, hi=64):
    """Each window's mean |difference| between adjacent bins lo..hi (62-250 Hz), colour range
    units: how ragged the spectrum is where contacts and collisions differ (a noise's periodogram
    over one window is ragged, so are components that interfere)."""
    return np.abs(np.diff(profiles[:, lo:hi + 1], axis=1)).mean(1) / 255


def roughness(profiles):
    """The windows' median roughness (window_roughness)."""
    return float(np.median(window_roughness(profiles)))


def roughness_loss(real, sim, qs=(0.1, 0.25, 0.5, 0.75, 0.9)):
    """Mean |quantile_sim - quantile_real| of the windows' roughness, colour range units: the
    distribution, not only the median."""
    return float(np.abs(np.quantile(window_roughness(real), qs) -
                        np.quantile(window_roughness(sim), qs)).mean())


def two_sample_auc(real, real_groups, sim, sim_groups, seed=0, limit=1500):
    """Grouped-fold ROC AUC of classifiers telling real (1) from simulated (0) profiles."""
    from sklearn.ensemble import HistGradientBoostingClassifier
    from sklearn.linear_model import LogisticRegression
    from sklearn.metrics import roc_auc_score
    from sklearn.model_selection import GroupKFold
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler
    rng = np.random.default_rng(seed)
    n = min(len(real), len(sim), limit)
    ir, is_ = rng.choice(len(real), n, replace=False), rng.choice(len(sim), n, replace=False)
    X = np.concatenate([real[ir], sim[is_]]) / 255
    y = np.concatenate([np.ones(n), np.zeros(n)])
    g = np.concatenate([real_groups[ir], 1_000_000 + sim_groups[is_]])
    folds = min(5, len(set(real_groups[ir])), len(set(sim_groups[is_])))
    if folds < 2:
        return {"linear": float("nan"), "trees": float("nan")}
    out = {}
    for name, make in (("linear", lambda: make_pipeline(StandardScaler(),
                                                        LogisticRegression(max_iter=2000))),
                       ("trees", lambda: HistGradientBoostingClassifier(max_iter=100,
                                                                        random_state=seed))):
        score = np.zeros(len(y))
        for tr, te in GroupKFold(folds).split(X, y, g):
            m = make().fit(X[tr], y[tr])
            score[te] = m.predict_proba(X[te])[:, 1]
        out[name] = float(roc_auc_score(y, score))
    return out


def report(real, sim, with_auc=True):
    (rp, rc, _, rg), (sp, sc, sg) = real, sim
    rows = {}
    for c, name in enumerate(CLASSES):
        r, s = rp[rc == c], sp[sc == c]
        if len(s) == 0:
            rows[name] = {"simulated_windows": 0}
            continue
        d_mean, d_sd = distance(r, s)
        row = {"real_windows": int(len(r)), "real_events": int(len(set(rg[rc == c]))),
               "simulated_windows": int(len(s)),
               "mean_distance": d_mean, "spread_distance": d_sd,
               "quantile_distance": quantile_loss(r, s),
               "roughness_real": roughness(r), "roughness_simulated": roughness(s)}
        if with_auc:
            row["auc"] = two_sample_auc(r, rg[rc == c], s, sg[sc == c])
        rows[name] = row
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dataset", help="thesis-format dataset (Train/{0,1,2}/*.png)")
    ap.add_argument("--logs", type=int, default=24, help="simulated logs (seeds 1001..)")
    ap.add_argument("--first-seed", type=int, default=1001)
    ap.add_argument("--sensor", default="calibrated", choices=["calibrated", "legacy"])
    ap.add_argument("--sensor-params", help="JSON sensing parameters for cacc-simulate")
    ap.add_argument("--simulate", default=os.path.join(os.path.dirname(__file__), "..", "build",
                                                       "bin", "cacc-simulate"))
    ap.add_argument("--json", help="also write the figures as JSON")
    a = ap.parse_args()
    if not os.access(a.simulate, os.X_OK):
        sys.exit(f"simulator_realism: error: {a.simulate}: not an executable (--simulate)")
    if a.logs < 2:
        sys.exit("simulator_realism: error: --logs must be at least 2")
    real = read_thesis_dataset(a.dataset)
    with tempfile.TemporaryDirectory() as tmp:
        paths = simulate_logs(a.simulate, range(a.first_seed, a.first_seed + a.logs), tmp,
                              a.sensor, a.sensor_params)
        sim = simulated_profiles(paths)
    rows = report(real, sim)
    print(f"sensor model: {a.sensor}{' + ' + a.sensor_params if a.sensor_params else ''}, "
          f"{a.logs} simulated logs against {a.dataset}")
    print(f"{'class':<11} {'real':>6} {'events':>6} {'sim':>6} {'mean':>6} {'spread':>6} "
          f"{'quant':>6} {'AUC lin':>7} {'AUC trees':>9}")
    for name, r in rows.items():
        if not r.get("simulated_windows"):
            print(f"{name:<11} no simulated windows")
            continue
        print(f"{name:<11} {r['real_windows']:>6} {r['real_events']:>6} {r['simulated_windows']:>6} "
              f"{r['mean_distance']:>6.3f} {r['spread_distance']:>6.3f} "
              f"{r['quantile_distance']:>6.3f} {r['auc']['linear']:>7.3f} "
              f"{r['auc']['trees']:>9.3f}")
    print("spectrum roughness (median |step| between adjacent bins 16-64), real / simulated: " +
          ", ".join(f"{name} {r['roughness_real']:.4f} / {r['roughness_simulated']:.4f}"
                    for name, r in rows.items() if r.get("simulated_windows")))
    sel = list(range(0, BINS, 8))
    for c, name in enumerate(CLASSES):
        for tag, (p, k) in (("real", (real[0], real[1])), ("sim", (sim[0], sim[1]))):
            m = p[k == c]
            if len(m):
                print(f"  {name:<11} {tag:<4} mean profile, bins 0,8,..,128: " +
                      " ".join(f"{v:.2f}" for v in m.mean(0)[sel] / 255))
    if a.json:
        with open(a.json + ".tmp", "w") as f:
            json.dump(rows, f, indent=1)
        os.replace(a.json + ".tmp", a.json)


if __name__ == "__main__":
    main()
