# Default parameters of the escooter_stability node.
#
# This file will hold the e-scooter model parameters of the paper's Table 1
# (SEAT eXS Kickscooter ES2); until they are filled in, the node uses the
# defaults embedded in the package. Installed to
# share/escooter_stability/config/ and loaded by
# launch/escooter_stability.launch.py.
escooter_stability:
  ros__parameters: {}
