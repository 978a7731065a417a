game: {person_color: black, max_plies: 120}
engine: {elo: 1500, options: {Hash: 16}}
board:
  square_size_m: 0.045
  tag_size_m: 0.03
  tags:
    - {id: 0, x_m: 0.02, y_m: 0.02}
    - {id: 5, size_m: 0.025, x_m: 0.41, y_m: 0.41, yaw_deg: 180}
sim: {light_dir_B: [0, 0, 1]}
