"""The 2D simulator: exact geometry kernels over a grid index (geometry, grid), YAML worlds (world),
the simulated robot (robot, params), the fused rollout (rollout) and pygame drawing (render).

Import the submodules directly; nothing is imported here so that kernels load without pygame.
"""
