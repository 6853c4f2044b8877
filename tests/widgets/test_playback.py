"""widgets.playback: the trajectory animations of the app."""

from __future__ import annotations

import re

import pytest

from uavirl_edu import ShortestPathPolicy, Trajectory, UAVEnv, rollout
from uavirl_edu.widgets.simulator import SimulatorController
from uavirl_edu.plots.flight import draw_trajectory_frame
from uavirl_edu.widgets.playback import trajectory_animation, trajectory_html

from .support import n_frames



# -- playback -------------------------------------------------------------------------------
def test_animation_html_of_the_current_episode_has_one_frame_per_state(controller):
    controller.set_mobility(True)
    controller.play()
    html = controller.animation_html()
    assert "<script" in html and "Animation" in html
    assert n_frames(html) == len(controller.trajectory) + 1


def test_any_trajectory_plays_back():
    env = UAVEnv()
    traj = rollout(env, ShortestPathPolicy(env, random_state=1), seed=1)
    html = trajectory_html(env.world, traj, interval_ms=100, dpi=30)
    assert n_frames(html) == len(traj) + 1
    assert "100.0" in html  # the interval between frames, in ms


def test_playback_loads_nothing_from_the_internet():
    """Labs are often offline: no stylesheet link, every button shows a glyph, no icon class."""
    env = UAVEnv()
    traj = rollout(env, ShortestPathPolicy(env, random_state=1), seed=1)
    html = trajectory_html(env.world, traj, dpi=30)
    assert "http://" not in html and "https://" not in html and "<link" not in html
    assert 'class="fa' not in html
    buttons = re.findall(r"<button[^>]*>\s*(.*?)</button>", html, flags=re.S)
    assert len(buttons) == 9 and all(b.strip() for b in buttons)


def test_gusts_are_drawn_as_dashed_arrows_after_the_move():
    c = SimulatorController(wind=1.0, random_state=2, policy="expert")
    c.play()
    from matplotlib.figure import Figure

    ax = Figure().add_subplot()
    artists = draw_trajectory_frame(ax, c.world, c.trajectory, len(c.trajectory),
                                    gusts=c.gusts)
    dashed = [a for a in artists if hasattr(a, "get_linestyle") and a.get_linestyle() == "--"]
    assert len(dashed) == len(c.gusts) > 0
    calm = draw_trajectory_frame(Figure().add_subplot(), c.world, c.trajectory,
                                 len(c.trajectory))
    assert len(artists) == len(calm) + 3 * len(c.gusts)  # the move's arrow, circle, the gust
    assert n_frames(c.animation_html()) == len(c.trajectory) + 1


def test_frame_errors_name_the_problem():
    env = UAVEnv()
    traj = rollout(env, ShortestPathPolicy(env, random_state=1), seed=1)
    from matplotlib.figure import Figure

    ax = Figure().add_subplot()
    assert draw_trajectory_frame(ax, env.world, traj, 3)
    with pytest.raises(ValueError, match=r"t = 7.*0\.\.6"):
        draw_trajectory_frame(ax, env.world, traj, 7)
    bare = Trajectory(traj.obs, traj.acts)
    with pytest.raises(ValueError, match="trajectory has no infos"):
        trajectory_html(env.world, bare)
    with pytest.raises(ValueError, match="interval_ms = 0 is invalid"):
        trajectory_animation(env.world, traj, interval_ms=0)
    with pytest.raises(ValueError, match=r"ue_positions_m has 1 entries.*\(7\)"):
        trajectory_animation(env.world, traj, ue_positions_m=[env.world.ue_positions_m])


