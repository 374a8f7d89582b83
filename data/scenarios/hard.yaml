# Hard conditions: each effect alone at the strong end of its range (effects.mode: cycle, so image i
# shows effect group i mod 12), at the paper's range of poses. Strengths are configuration chosen
# to be well beyond what the detector is specified for (moderate.yaml), not measured values.
name: hard
camera:
  preset: paper
helipad:
  size_m: 0.19
  look: paper
pose:
  distance_sizes: [2, 8]
  tilt_deg: [0, 45]
  yaw_deg: [-180, 180]
  border_cut: [0.3, 0.5]
scene:
  decoys: [0, 2]
  wear: [0.4, 0.6]
  dirt_blobs: [4, 8]
  dirt_size_sizes: 0.15
  scratches: [3, 6]
  shadows: [1, 2]
  shadow_factor: [0.2, 0.3]
effects:
  mode: cycle
  illumination: [0.2, 0.25]
  gradient: [0.7, 0.9]
  glare_dn: [400, 800]   # linear DN added to the exposure: saturates the pad locally
  read_noise_dn: [10, 12]
  shot_noise_dn: [12, 15]
  motion_blur_px: [8, 12]
  defocus_sigma_px: [2.5, 3.5]
  jpeg_quality: [8, 15]
  occlusion_fraction: [0.4, 0.5]
  rain_streaks: [250, 400]
  rain_opacity: [0.5, 0.7]
