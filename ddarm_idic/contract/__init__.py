"""The package's contract as data: every topic (``topics``) and every node's parameters (one
module per node, ``catalogue`` lists them); ROS-free. Generated tables: docs/nodes.md."""
