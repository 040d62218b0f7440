"""Dynamics: the compiled algorithms (RNEA, CRBA, ABA) on a model and a workspace, the paper's
Lagrange formulation, symbolic derivation, Coriolis matrix and energy. They know nothing of
the fluid: the public functions that put the arm in water are in hydroarm.plant."""
