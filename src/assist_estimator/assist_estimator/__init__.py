"""Kalman hand tracker with dropout handling, and box co-transport by imitation."""
