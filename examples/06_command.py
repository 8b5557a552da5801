"""A spoken command (Fig. 1, Sec. 2): named things in a scene built in Python, a command
interpreted into segments, told back in words, then planned segment by segment."""

import safeplan as sp

robot = sp.robots.planar3()
anna = sp.Human.standing([1.25, 0.25, -1.05], [-1, 0, 0], name="Anna", right_hand=[0.85, 0.2, 0])
scene = sp.Scene(
    robot,
    humans=[anna],
    objects=[
        sp.Thing("ball", colour="red", held_by="Anna", grasp_height=0.1),
        sp.Thing("shelf", support=sp.Support(top=-0.1, place=(0.0, 0.75))),
    ],
)
task = sp.interpret(scene, "Could you take the red ball from Anna and put it on the shelf?")
print(task.describe())
planner = sp.SafePlanner(
    stages=sp.Stages(stage1=(0.2, 0.0, 0.8), stage2=(0.9, 0.0, 0.1), threshold=0.3),
    cost=sp.CostSettings(criterion="sum"),
)
plan = sp.plan_task(planner, scene, [1.5708, 0.0, 0.0], task.segments)
for seg, result in zip(task.segments, plan, strict=True):
    print(f"{seg.name}: {result.status}, {len(result.path)} waypoints")
try:
    sp.interpret(scene, "hand the blue ball to Anna")
except sp.CommandError as e:
    print(f"refused: {e}")
