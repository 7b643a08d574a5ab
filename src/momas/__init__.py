"""momas: a multi-agent Contract-Net controller for mobile manipulators.

Layers (dependencies point downwards only): cli -> experiments -> runtime -> control -> acl -> robot.
"""

__version__ = "0.1.0"
