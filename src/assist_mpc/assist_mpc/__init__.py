"""Sloshing-aware model predictive control for carrying a glass of water."""
