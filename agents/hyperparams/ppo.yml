# PPO hyperparameters per environment id, in rl-zoo3's conventions: every key other than
# those listed below is an argument of stable_baselines3.PPO(...). Read with yaml.safe_load
# (no eval): policy_kwargs is a mapping.
#
#   n_envs          parallel environments (SubprocVecEnv when > 1)
#   n_timesteps     training env steps, summed over the envs
#   policy          the SB3 policy class name
#   normalize       VecNormalize arguments (false: none); the reward is never normalised in
#                   the evaluation
#   env_kwargs      environment keywords of this agent (the action scale of a residual)
#   zero_head       zero action_net's weight and bias: the residual starts exactly at 0
#   warmup_steps    critic warm-up: the actor is frozen (only the value net learns) for this
#                   many env steps
#   action_modes    per action mode, settings that differ (merged over the ones above)
#
# `python -m agents.train_ppo` takes these for its --env-id and --action-mode; options given
# on the command line win. An id without an entry takes `default`.

default:
  n_envs: 2
  n_timesteps: 100000
  policy: MlpPolicy
  normalize: false
  zero_head: true
  warmup_steps: 0
  env_kwargs: {}
  learning_rate: 3.0e-4
  n_steps: 1024
  batch_size: 64
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs:
    log_std_init: -2.0
    net_arch: [64, 64]
  action_modes:
    direct:
      zero_head: false
      policy_kwargs:
        log_std_init: -0.5
        net_arch: [64, 64]

hqp_env/TransportMiscalibrated-v0: &plant_task
  n_envs: 1
  n_timesteps: 300000
  policy: MlpPolicy
  # No VecNormalize: the observation is order 1 by design, and normalising it scales up the
  # features that are nearly constant while carrying (the stage, the cosines of small angles,
  # offset-point errors of a millimetre) until their jitter is noise the policy reacts to. In
  # the pilots (one seed each, 50k steps, validation episodes) every normalised run drifted
  # above the HQP's pin force (51 to 59 N against 48 N) while the same settings without it
  # went below (42 N).
  normalize: false
  zero_head: true
  warmup_steps: 10000
  env_kwargs:
    action_scale: [0.2, 0.7]
  learning_rate: 3.0e-4
  n_steps: 2048
  batch_size: 64
  n_epochs: 10
  # A short horizon (γ = 0.9: about 10 periods, 0.5 s): the pin force a residual causes is
  # felt within a few periods, and a long horizon only adds the variance of the whole
  # episode's returns to its advantages. In the pilots (training seed 1, 150k steps, the
  # validation episodes) the validation pin force went from the HQP's 48 N to 29 N with
  # γ = 0.9, λ = 0.9, to 40 N with γ = 0.95 (and 40 N with the former γ = 0.99, λ = 0.95).
  gamma: 0.9
  gae_lambda: 0.9
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  policy_kwargs:
    log_std_init: -2.0
    net_arch: [128, 128]
  action_modes:
    gain_residual:
      # u = u_hqp (1 + g a): gains of up to ±25 % (a radius within ±10 % needs ±11 %)
      env_kwargs:
        action_scale: [0.25, 0.25]
    safe_residual:
      # trained, and committed, before the discount pilots
      gamma: 0.99
      gae_lambda: 0.95
    direct:
      # plain PPO: the command itself, at the full speeds, from a random start; it must
      # learn to navigate, a long-horizon task (and was trained before the discount pilots)
      env_kwargs: {}
      zero_head: false
      warmup_steps: 0
      gamma: 0.99
      gae_lambda: 0.95
      policy_kwargs:
        log_std_init: -0.5
        net_arch: [128, 128]

hqp_env/TransportRandomPlant-v0: *plant_task
