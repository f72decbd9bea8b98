# Fulcrum sweep: the bundled example jump simulated with the fulcrum at five
# settings across the Duraflex's 0.58 m range (ahead 2.59 m .. back 3.17 m).
experiment:
  name: fulcrum sweep
  landmarks: ../../examples/forward_jump/landmarks.csv  # relative to this file
  sweep:
    key: board.fulcrum     # metres from the free end
    values: [2.59, 2.735, 2.88, 3.025, 3.17]
  optimise: false          # true: also optimise the timing at every setting
board:
  model: table
  contact_m: 0.2
