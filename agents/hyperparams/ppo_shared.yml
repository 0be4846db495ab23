# PPO hyperparameters of the shared policy (agents.train_shared), per environment id, in the
# conventions of ppo.yml (see its header), with two differences of counting: n_timesteps and
# warmup_steps count team steps (one per control period), and n_steps is per robot slot, so a
# rollout has n_steps * n_envs * n robot steps (2048 for the 4 robots below).
#
# n_envs copies of the parallel env run in the training process (one slot per robot).

default: &shared
  n_envs: 1
  n_timesteps: 300000
  policy: MlpPolicy
  normalize: false
  zero_head: true
  warmup_steps: 10000
  env_kwargs:
    action_scale: [0.2, 0.7]
  learning_rate: 3.0e-4
  n_steps: 512
  batch_size: 256
  n_epochs: 10
  gamma: 0.9  # the discount of the centralised residual (see ppo.yml)
  gae_lambda: 0.9
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  policy_kwargs:
    log_std_init: -2.0
    net_arch: [128, 128]
  action_modes:
    gain_residual:
      # u = u_hqp (1 + g a), as the centralised gain residual (see ppo.yml)
      env_kwargs:
        action_scale: [0.25, 0.25]
    direct:
      env_kwargs: {}
      zero_head: false
      warmup_steps: 0
      gamma: 0.99
      gae_lambda: 0.95
      policy_kwargs:
        log_std_init: -0.5
        net_arch: [128, 128]

hqp_env/TransportMiscalibrated-v0: *shared
hqp_env/TransportRandomPlant-v0: *shared
