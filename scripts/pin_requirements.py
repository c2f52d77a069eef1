"""Write requirements.txt from `pip freeze --all` of a venv built from requirements.in.

The ROS wheels (ros-foo-bar) also register dist-info under the ROS package name
(foo_bar) that PyPI does not serve; those duplicates are dropped so that
`pip install -r requirements.txt` resolves on a machine that has never seen them.
"""

import sys

frozen = [line.strip() for line in sys.stdin if "==" in line and not line.startswith("-e")]
names = {line.split("==")[0].lower() for line in frozen}
print("# Pinned from requirements.in on Python 3.11 (make lock). Jazzy wheels only.")
for line in frozen:
    name = line.split("==")[0]
    if name.lower() == "pip" or "ros-" + name.lower().replace("_", "-") in names:
        continue
    print(line)
