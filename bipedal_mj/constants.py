"""Constants of Gymnasium's Box2D ``BipedalWalker-v3``, taken verbatim from its source.

Lengths are Box2D world units (pixels / SCALE); PlanarBiped uses the same units, so positions,
speeds and rewards are directly comparable with the Box2D environment.
"""

import math

FPS = 50
SCALE = 30.0
MOTORS_TORQUE = 80.0
SPEED_HIP = 4.0
SPEED_KNEE = 6.0
LIDAR_RANGE = 160 / SCALE
N_LIDAR = 10
INITIAL_RANDOM = 5.0

LEG_H = 34 / SCALE  # the shapes' other sizes are in envs/planar_biped.xml

VIEWPORT_W = 600
VIEWPORT_H = 400

TERRAIN_STEP = 14 / SCALE
TERRAIN_LENGTH = 200  # in steps
TERRAIN_HEIGHT = VIEWPORT_H / SCALE / 4
TERRAIN_GRASS = 10  # low long are grass spots, in steps
TERRAIN_STARTPAD = 20  # in steps

HIP_RANGE = (-0.8, 1.1)
KNEE_RANGE = (-1.6, -0.1)

# The walker reaches "the far end" here and the episode terminates.
TERRAIN_END_X = (TERRAIN_LENGTH - TERRAIN_GRASS) * TERRAIN_STEP
# Where Box2D spawns the hull's polygon origin.
INIT_X = TERRAIN_STEP * TERRAIN_STARTPAD / 2
INIT_Y = TERRAIN_HEIGHT + 2 * LEG_H

# Observation bounds exactly as Box2D declares them.
OBS_HIGH = [math.pi, 5.0, 5.0, 5.0] + [math.pi, 5.0, math.pi, 5.0, 5.0] * 2 + [1.0] * N_LIDAR
OBS_LOW = (
    [-math.pi, -5.0, -5.0, -5.0] + [-math.pi, -5.0, -math.pi, -5.0, -0.0] * 2 + [-1.0] * N_LIDAR
)
