"""Robot-neutral motion for described legged robots: IK, terrain, paths and gaits.

- :mod:`envs.motion.chains`: limb chains of a description, forward kinematics and Jacobians;
- :mod:`envs.motion.ik`: damped-least-squares IK with joint limits and reachability errors;
- :mod:`envs.motion.model`: a description's base frame, nominal stance and footholds;
- :mod:`envs.motion.terrain`, :mod:`envs.motion.path`: ground height and base paths;
- :mod:`envs.motion.gait`: crawl and trot along a path over terrain, as sampled motion;
- :mod:`envs.motion.keyframes`: keyframes naming every joint, to arrays.
"""
