#error "this library must not include MuJoCo: see cmake/mujoco_free/mujoco/mujoco.h"
