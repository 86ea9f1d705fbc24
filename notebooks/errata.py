# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Errata: the printed equations, run
#
# Each deviation from the printed text is a named variant in the configuration;
# here each printed variant is run next to the derived one (this run's
# configuration, `AFHSM_CONFIG`).  The report's errata table holds the same
# evidence (`results/tables/errata.json`).

# %%
import matplotlib.pyplot as plt
import numpy as np

import afhsm

cfg = afhsm.default_config()
SC = "convex"

# %% [markdown]
# ## Eq (26) vs Eq (48): the second sliding surface
# Printed: S2 = Ṡ1 − S1.  Eqs (48)–(50) use S2 = Ṡ1 + S1.  On S2 = Ṡ1 − S1 = 0 the
# error obeys ė1 = +e1.

# %%
fig, ax = plt.subplots(figsize=(8, 3.5))
for surface in ("eq48", "eq26"):
    r = afhsm.simulate(SC, "afhsm", cfg, record=10, surface=surface, on_divergence="return")
    e = np.linalg.norm(r.w[:, :2] - r.w_d[:, :2], axis=1)
    outcome = f"diverged at {r.metrics['t_stop']:.1f} s" if r.metrics["status"] else "finished"
    ax.semilogy(r.t, e + 1e-9, label=f"surface={surface}: {outcome}")
ax.set(xlabel="t (s)", ylabel="position error (m)", title="Eq (26) as printed diverges")
ax.legend()
plt.show()

# %% [markdown]
# ## Eq (45) / Eq (53): the sign of the update law
# Substituting Eq (44) into Eq (43) gives −ψ_d Λ̃ (printed +); the printed update law
# Λ̇ = −2ψ_dᵀS2 then moves the estimate away from the disturbance.


# %%
def mean_1s(y, n=100):  # 1 s moving mean of a 10 ms series (lambda_o chatters with sign(S2))
    return np.convolve(y, np.ones(n) / n, mode="same")


fig, axes = plt.subplots(1, 2, figsize=(11, 3.5))
for adaptation, col in (("derived", "C0"), ("eq53", "C1")):
    r = afhsm.simulate(SC, "afhsm", cfg, record=10, adaptation=adaptation, on_divergence="return")
    axes[0].semilogy(r.t, r.V, color=col, label=f"adaptation={adaptation}")
    axes[1].plot(r.t, r.lambda_hat[:, 1], color=col, lw=2, label=f"λ̂_y, {adaptation}")
    axes[1].plot(r.t, mean_1s(r.lambda_o[:, 1]), color=col, lw=0.8, ls=":", label=f"λ_o,y (1 s mean), {adaptation}")
axes[0].set(xlabel="t (s)", ylabel="V, Eq (46)", title="Lyapunov function")
axes[1].set(xlabel="t (s)", ylabel="m/s²", title="estimate vs total disturbance (y)")
for ax in axes:
    ax.legend()
plt.show()

# %% [markdown]
# ## Eq (31): the missing factor τ_w
# With exact parameters and no friction, the realised total disturbance equals
# −σ/(1+σ) τ_w + Δτ + I⁻¹δ; the printed −σ/(1+σ) + Δτ + λ does not.

# %%
from afhsm.study.errata import eq31_config, eq31_forms

r = afhsm.simulate(SC, "sm", eq31_config(cfg), record=10)
corr, prin = eq31_forms(r)
print("max |corrected - realised| =", np.abs(corr - r.lambda_o).max())
print("max |printed   - realised| =", np.abs(prin - r.lambda_o).max())
fig, ax = plt.subplots(figsize=(8, 3.2))
ax.plot(r.t, r.lambda_o[:, 0], "k", lw=1, label="realised λ_o,x")
ax.plot(r.t, corr[:, 0], "C0--", label="Eq (31) corrected")
ax.plot(r.t, prin[:, 0], "C3:", label="Eq (31) as printed")
ax.set(xlabel="t (s)", ylabel="m/s²", title="Eq (31): total disturbance, x axis")
ax.legend()
plt.show()

# %% [markdown]
# ## Eq (7): wheel speeds from positions
# With positions, the friction direction is unrelated to the motion and friction
# does positive work; the evidence table gives the fraction of samples.

# %%
import json
import os
from pathlib import Path

ev = json.loads((Path(os.environ.get("AFHSM_RESULTS", "results")) / "tables" / "errata.json").read_text())
for e in ev:
    print(f"{e['id']:16s} {e['equation']:32s} evidence: {json.dumps(e['evidence'])[:200]}")
