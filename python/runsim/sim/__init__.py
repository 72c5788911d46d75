"""Simulation: the plants (point mass, the MuJoCo biped) and the closed loops that drive them."""
