# Robot description of the shipped robot warec_like (see envs/robots/description.py).
# Its values reproduce the stored placement results exactly: the postures are
# envs.assets.warec_like.POSTURES (checked by tests/test_robot_description.py).
name: warec_like
urdf: warec_like.urdf
up_axis: "+z"
forward_axis: "+x"
# The contact point is the centre of the sole (the foot box's outer face).
limbs:
  - name: FL
    joints: [FL_hip_roll, FL_hip_pitch, FL_hip_yaw, FL_knee_pitch, FL_ankle_yaw, FL_ankle_pitch, FL_ankle_roll]
    end_effector: FL_foot
    contact_point: [0.0526, 0.0, 0.0176]
  - name: FR
    joints: [FR_hip_roll, FR_hip_pitch, FR_hip_yaw, FR_knee_pitch, FR_ankle_yaw, FR_ankle_pitch, FR_ankle_roll]
    end_effector: FR_foot
    contact_point: [0.0526, 0.0, 0.0176]
  - name: RL
    joints: [RL_hip_roll, RL_hip_pitch, RL_hip_yaw, RL_knee_pitch, RL_ankle_yaw, RL_ankle_pitch, RL_ankle_roll]
    end_effector: RL_foot
    contact_point: [-0.0526, 0.0, 0.0176]
  - name: RR
    joints: [RR_hip_roll, RR_hip_pitch, RR_hip_yaw, RR_knee_pitch, RR_ankle_yaw, RR_ankle_pitch, RR_ankle_roll]
    end_effector: RR_foot
    contact_point: [-0.0526, 0.0, 0.0176]
# Radians, every joint; the trunk heights above flat ground are in envs.assets.warec_like.POSTURES.
postures:
  zero:
    FL_hip_roll: -0.0
    FL_hip_pitch: -0.0
    FL_hip_yaw: 0.0
    FL_knee_pitch: -0.0
    FL_ankle_yaw: 0.0
    FL_ankle_pitch: -0.0
    FL_ankle_roll: -0.0
    FR_hip_roll: 0.0
    FR_hip_pitch: -0.0
    FR_hip_yaw: -0.0
    FR_knee_pitch: -0.0
    FR_ankle_yaw: -0.0
    FR_ankle_pitch: -0.0
    FR_ankle_roll: 0.0
    RL_hip_roll: 0.0
    RL_hip_pitch: 0.0
    RL_hip_yaw: 0.0
    RL_knee_pitch: 0.0
    RL_ankle_yaw: 0.0
    RL_ankle_pitch: 0.0
    RL_ankle_roll: 0.0
    RR_hip_roll: -0.0
    RR_hip_pitch: 0.0
    RR_hip_yaw: -0.0
    RR_knee_pitch: 0.0
    RR_ankle_yaw: -0.0
    RR_ankle_pitch: 0.0
    RR_ankle_roll: -0.0
  stand:
    FL_hip_roll: 0.3490658503988659
    FL_hip_pitch: -0.3490658503988659
    FL_hip_yaw: 0.0
    FL_knee_pitch: 1.1344640137963142
    FL_ankle_yaw: 0.0
    FL_ankle_pitch: 0.7853981633974483
    FL_ankle_roll: -0.0
    FR_hip_roll: -0.3490658503988659
    FR_hip_pitch: -0.3490658503988659
    FR_hip_yaw: -0.0
    FR_knee_pitch: 1.1344640137963142
    FR_ankle_yaw: -0.0
    FR_ankle_pitch: 0.7853981633974483
    FR_ankle_roll: 0.0
    RL_hip_roll: -0.3490658503988659
    RL_hip_pitch: 0.3490658503988659
    RL_hip_yaw: 0.0
    RL_knee_pitch: -1.1344640137963142
    RL_ankle_yaw: 0.0
    RL_ankle_pitch: -0.7853981633974483
    RL_ankle_roll: 0.0
    RR_hip_roll: 0.3490658503988659
    RR_hip_pitch: 0.3490658503988659
    RR_hip_yaw: -0.0
    RR_knee_pitch: -1.1344640137963142
    RR_ankle_yaw: -0.0
    RR_ankle_pitch: -0.7853981633974483
    RR_ankle_roll: -0.0
  crawl:
    FL_hip_roll: 0.7853981633974483
    FL_hip_pitch: -1.2217304763960306
    FL_hip_yaw: 0.0
    FL_knee_pitch: 1.9198621771937625
    FL_ankle_yaw: 0.0
    FL_ankle_pitch: 0.8726646259971648
    FL_ankle_roll: -0.0
    FR_hip_roll: -0.7853981633974483
    FR_hip_pitch: -1.2217304763960306
    FR_hip_yaw: -0.0
    FR_knee_pitch: 1.9198621771937625
    FR_ankle_yaw: -0.0
    FR_ankle_pitch: 0.8726646259971648
    FR_ankle_roll: 0.0
    RL_hip_roll: -0.7853981633974483
    RL_hip_pitch: 1.2217304763960306
    RL_hip_yaw: 0.0
    RL_knee_pitch: -1.9198621771937625
    RL_ankle_yaw: 0.0
    RL_ankle_pitch: -0.8726646259971648
    RL_ankle_roll: 0.0
    RR_hip_roll: 0.7853981633974483
    RR_hip_pitch: 1.2217304763960306
    RR_hip_yaw: -0.0
    RR_knee_pitch: -1.9198621771937625
    RR_ankle_yaw: -0.0
    RR_ankle_pitch: -0.8726646259971648
    RR_ankle_roll: -0.0
reference_posture: zero
symmetry_planes: [x, y]
excluded_links: ["*_hip_roll_link", "*_yaw_link", "*_ankle_roll_link", "*_foot"]
contact_tolerance: 0.03
candidate_spacing: 0.2
symmetry_tolerance: 0.0001
