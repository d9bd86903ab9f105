"""halfcar: exact lift-off dynamics of the roll-plane half-car."""
