"""Fig. 1a of Guarino & Ciliberto from Python: the Young modulus against porosity.

The paper's Fig. 1a shows E = (1 − 2Φ) E0 (100 runs of 100 × 100 per point); here 20
runs of 50 × 50 per porosity, a few seconds. Writes fig1a.png (or the path given as
the first argument) when matplotlib is installed, and prints the table either way.

    python python/examples/fig1a.py [fig1a.png]
"""

import sys

import numpy as np

import thermofrac

porosities = np.linspace(0.0, 0.4, 9)
runs = [thermofrac.modulus(size=50, porosity=phi, samples=20, seed=1) for phi in porosities]
E = np.array([r.modulus.mean() for r in runs])
error = np.array([r.modulus.std(ddof=1) / np.sqrt(len(r)) for r in runs])

print(" Φ      ⟨E⟩      ± stderr   1 − 2Φ")
for phi, e, s in zip(porosities, E, error):
    print(f"{phi:.2f}  {e:.4f}  ± {s:.4f}   {1 - 2 * phi:.4f}")

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib is not installed: no figure")
    sys.exit(0)

fig, ax = plt.subplots(figsize=(5, 4))
ax.errorbar(porosities, E, yerr=error, fmt="o", label="spring network, 50 × 50")
ax.plot(porosities, 1 - 2 * porosities, "--", label="E = (1 − 2Φ) E0")
ax.set_xlabel("porosity Φ")
ax.set_ylabel("Young modulus E / E0")
ax.legend()
fig.tight_layout()
out = sys.argv[1] if len(sys.argv) > 1 else "fig1a.png"
fig.savefig(out, dpi=120)
print(f"wrote {out}")
