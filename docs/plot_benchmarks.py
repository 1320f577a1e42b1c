"""Draws docs/bench_step_scaling.png from criterion's results.

Run after `cargo bench -p aerate-benches --bench engine -- step`:
    python3 docs/plot_benchmarks.py
It reads target/criterion/step/<scene>/<n>/new/estimates.json (the medians).
"""
import json
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

root = pathlib.Path(__file__).resolve().parent.parent
base = root / "target" / "criterion" / "step"
fig, ax = plt.subplots(figsize=(7, 4.5), dpi=110)
for scene, style in [("pool", "o-"), ("splash", "s-"), ("sheet", "^-")]:
    pts = []
    d = base / scene
    if not d.is_dir():
        continue
    for sub in d.iterdir():
        est = sub / "new" / "estimates.json"
        if sub.name.isdigit() and est.exists():
            ms = json.loads(est.read_text())["median"]["point_estimate"] / 1e6
            pts.append((int(sub.name), ms))
    pts.sort()
    if pts:
        ax.plot([p[0] for p in pts], [p[1] for p in pts], style, label=scene)
        for n, ms in pts:
            ax.annotate(f"{ms:.3g} ms", (n, ms), textcoords="offset points", xytext=(4, -10), fontsize=7)
target = base / "pool+100k-bubbles_1000000" / "new" / "estimates.json"
if target.exists():
    ms = json.loads(target.read_text())["median"]["point_estimate"] / 1e6
    ax.plot([1e6], [ms], "k*", markersize=10, label="pool + 100k bubbles (target 20 ms)")
    ax.annotate(f"{ms:.3g} ms", (1e6, ms), textcoords="offset points", xytext=(-44, 4), fontsize=7)
ns = [2.5e4, 4e6]
ax.plot(ns, [n * 20e-6 for n in ns], "k--", linewidth=0.8, label="20 ns per particle (target)")
ax.set_xscale("log")
ax.set_yscale("log")
ax.set_xlabel("water particles")
ax.set_ylabel("median time per step (ms), one thread")
ax.set_title("aerate: full step vs water particles (2-core EPYC VM)")
ax.grid(True, which="both", alpha=0.3)
ax.legend(fontsize=8)
fig.tight_layout()
out = root / "docs" / "bench_step_scaling.png"
fig.savefig(out)
print(out)
