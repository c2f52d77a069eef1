"""The path of 5 poses the PosePath tests use (no tests here): a square in the Panda's vertical
plane x = 0.45 m, the hand pointing down, turning 45 degrees about z at the third corner."""

import math

LIMITS = {"max_velocity": (0.2, 0.8), "max_acceleration": (1.0, 3.0), "max_jerk": (10.0, 30.0)}
DOWN = [1.0, 0.0, 0.0, 0.0]  # x, y, z, w: the hand pointing down
TURNED = [math.cos(math.pi / 8), math.sin(math.pi / 8), 0.0, 0.0]  # down, 45 deg about z
SQUARE = [
    ([0.45, 0.00, 0.45], DOWN),
    ([0.45, 0.10, 0.45], DOWN),
    ([0.45, 0.10, 0.55], TURNED),
    ([0.45, 0.00, 0.55], DOWN),
    ([0.45, 0.00, 0.45], DOWN),
]
