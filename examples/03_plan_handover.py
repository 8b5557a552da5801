"""A hand-over with the safe planner beside best-first without danger (Sec. 5, Figs. 8-9)."""

import safeplan as sp

robot = sp.robots.puma560()
person = sp.Human.seated(position=[1.1, 0.0, -0.66], facing=[-1, 0, 0])
scene = sp.Scene(
    robot, humans=[person], obstacles=[sp.Box(center=[0.45, -0.55, -0.25], size=[0.4, 0.3, 0.4])]
)
start = [0.0, 0.2, -0.4, 0.0, 0.0, 0.0]
goal = person.hand_position("right")
for planner in (sp.SafePlanner(), sp.BestFirstPlanner()):
    r = planner.plan(scene, start, goal, interactive=True, target="right_hand")
    s = r.summary()
    print(
        f"{planner.name:<22} {r.status:<8} {s['waypoints']:>3} waypoints  mean I "
        f"{r.metrics['inertia'].mean():.3f}  mean D_CM {r.metrics['com_distance'].mean():.3f} m"
        f"  {s['planning_ms']:.1f} ms"
    )
