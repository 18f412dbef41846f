"""Grasps JSON → geometry_msgs/PoseArray (ROS 2), or a PoseArray-shaped dict without ROS.

    python ros2_pose_array.py grasps.json      # prints the message (or dict)

The poses are the grasp centres (tcp) with the gripper orientation, a then b
of each pair (a = the right arm, docs/grasps-json.md); the header's frame_id
is the file's. The quaternions come from the engine (glam), not from here.
"""
import json
import sys


def pose_array(doc):
    poses = [{"position": dict(zip("xyz", g["tcp"])), "orientation": dict(zip("xyzw", g["quaternion_xyzw"]))}
             for p in doc["pairs"] for g in (p["a"], p["b"])]
    msg = {"header": {"frame_id": doc["frame_id"]}, "poses": poses}
    try:  # a real message where ROS 2 is installed
        from geometry_msgs.msg import Point, Pose, PoseArray, Quaternion
        from std_msgs.msg import Header
    except ImportError:
        return msg
    return PoseArray(header=Header(frame_id=msg["header"]["frame_id"]),
                     poses=[Pose(position=Point(**q["position"]), orientation=Quaternion(**q["orientation"])) for q in poses])


if __name__ == "__main__":
    print(pose_array(json.load(open(sys.argv[1]))))
