"""
The paper's figures, reproduced
===============================

``hmicro paper`` runs every test of the paper's sections 2 and 3.2 and draws the figures that
docs/paper.md describes (a few seconds: the increments are solved in the kernel). Each figure
is shown as it is written; the table of docs/paper.md holds the numbers behind them.
"""
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt

import hmicro.paper

out = Path(tempfile.mkdtemp())
hmicro.paper.reproduce(out)

# %%
# Each PNG written by ``hmicro paper --out DIR``:
for png in sorted(out.glob("*.png")):
    img = plt.imread(png)
    h, w = img.shape[:2]
    fig = plt.figure(figsize=(w/100, h/100), dpi=100)
    fig.figimage(img)
    fig.text(0.01, 0.99, png.name, va="top", fontsize=8, color="0.4")
