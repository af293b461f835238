"""Three lines from a walk to a pandas plot (Fig. 5's hip speed over time).
Run: python python/examples/pandas_plot.py  (needs pandas and matplotlib)"""

import biped

df = biped.run("paper", duration=10).to_pandas()
ax = df.plot(x="time_s", y="hip_vx", ylabel="hip speed (m/s)", legend=False)
ax.figure.savefig("hip_speed.png", dpi=120)
print("wrote hip_speed.png")
