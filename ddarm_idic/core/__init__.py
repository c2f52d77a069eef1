"""ROS-free numerical core: numpy arrays and a Pinocchio model in, numpy arrays out.

Every function cites the equation of the paper ("Extended impedance control of
redundant manipulators") it implements.  Nothing here assumes three joints or a
planar task: n comes from the model, m from the chosen task axes, r = n - m.
"""
