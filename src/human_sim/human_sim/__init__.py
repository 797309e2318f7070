"""The simulated person: head, torso, hands and arm poses for every thesis scenario, true and as measured."""
