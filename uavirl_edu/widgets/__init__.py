"""ipywidgets controls (no Qt, no Tk): thin adapters over plain controller functions."""
