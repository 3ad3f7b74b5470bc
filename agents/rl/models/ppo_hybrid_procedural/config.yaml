config:
  algo: ppo_hybrid
  env_id: ManySensor/Procedural-v0
  seed: 0
  n_timesteps: 32000
  n_envs: 2
  vec_env: subproc
  env_kwargs:
    image_scale: 0.5
    resolution: 0.1
    episode_length: 100
    k_max: 1
    family:
    - corridor
    - ladder
    - reveal
    - room
    - rubble
    - stairs
    - terrain
    split: train
    difficulty: 0.5
    randomisation:
      noise_scale:
      - 0.5
      - 2.0
      rotation_jitter_deg: 3.0
  normalize:
    norm_obs: false
    norm_reward: true
  eval_freq: 8000
  n_eval_episodes: 3
  eval_seed: 10000
  checkpoint_freq: 4000
  keep_checkpoints: 2
  torch_threads: 1
  reference_agents:
  - round_robin
  - calibrated
  algo_kwargs:
    n_steps: 100
    batch_size: 100
    n_epochs: 10
    learning_rate: 0.0003
    gamma: 0.99
    gae_lambda: 0.95
    ent_coef: 0.01
    clip_range: 0.2
  policy_kwargs:
    features_extractor_kwargs:
      camera_dim: 32
      global_dim: 32
effective:
  rollout: 200
  eval_every: 8000
  checkpoint_every: 4000
versions:
  python: 3.11.7
  torch: 2.13.0+cpu
  stable_baselines3: 2.9.2
  sb3_contrib: 2.9.2
  gymnasium: 1.4.0
  numpy: 2.4.6
