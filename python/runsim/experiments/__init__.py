"""Experiments of the thesis: chapter 5 (point mass, :mod:`.pointmass`) and chapter 7 (robot, :mod:`.robot`)."""
