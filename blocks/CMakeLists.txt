# Quadrotor control blocks (metrics, controllers, mixer) arrive with their
# issues; this layer is empty in the foundation.
