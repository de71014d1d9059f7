"""Figures for the report: one module per stage, each writing PNGs under results/<session>/plots/."""
