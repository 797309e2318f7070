"""Potential-field planners for robotic feeding and dressing."""
