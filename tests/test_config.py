"""The config schema: every option composes; every bad value is refused before work starts, naming key and value."""

from __future__ import annotations

import pytest
from hydra.errors import ConfigCompositionException, MissingConfigException
from omegaconf.errors import ValidationError

from herlab.config import ConfigError, Seeding, run_name

from conftest import GROUPS, compose_cfg, group_options, run_cli, typed_cfg

# Options that need a partner from another group to make a valid run.
PARTNERS = {("algo", "dqn"): ["env=bit_flip", "noise=none"]}


def test_every_group_has_options():
    for group in GROUPS:
        assert group_options(group), f"conf/{group} has no options"
    assert group_options("algo") == ["ddpg", "dqn", "td3"]
    assert group_options("buffer") == ["her", "hgr", "per", "uniform"]
    assert group_options("strategy") == ["episode", "final", "future", "random"]
    assert group_options("noise") == ["gaussian", "none", "ou"]
    assert group_options("budget") == ["bitflip", "default", "hgr", "paper", "tiny"]
    assert len(group_options("env")) == 9


@pytest.mark.parametrize("group,option", [(g, o) for g in GROUPS for o in group_options(g)])
def test_every_option_composes_and_validates(group, option):
    cfg = typed_cfg([f"{group}={option}", *PARTNERS.get((group, option), [])])
    node = getattr(cfg, group)
    if hasattr(node, "name"):
        assert node.name == option


def test_defaults_are_the_her_paper_setup():
    cfg = typed_cfg()
    assert (cfg.algo.name, cfg.buffer.name, cfg.strategy.name, cfg.env.id) == ("ddpg", "her", "future", "FetchReach-v4")
    assert cfg.k == 4 and cfg.seed == 0 and cfg.seeding == Seeding.shared
    assert cfg.algo.net_arch == [256, 256, 256]
    assert (cfg.algo.gamma, cfg.algo.polyak, cfg.algo.learning_rate, cfg.algo.action_l2) == (0.98, 0.95, 1e-3, 1.0)
    assert (cfg.algo.clip_obs, cfg.algo.norm_clip) == (200.0, 5.0)
    assert (cfg.noise.name, cfg.noise.sigma, cfg.noise.random_eps) == ("gaussian", 0.2, 0.3)
    paper = typed_cfg(["budget=paper"]).budget
    assert (paper.cycles, paper.episodes_per_cycle, paper.batches_per_cycle, paper.batch_size, paper.eval_episodes) == (
        50, 2, 40, 256, 10,
    )


def test_budget_fields_override():
    cfg = typed_cfg(["budget.epochs=5", "budget=tiny"])
    assert cfg.budget.epochs == 5


def test_seeding_values():
    assert typed_cfg(["seeding=independent"]).seeding == Seeding.independent


@pytest.mark.parametrize(
    "overrides,exception",
    [
        (["buffer=nope"], MissingConfigException),
        (["algo=sac"], MissingConfigException),
        (["k=abc"], ConfigCompositionException),
        (["env.n_bits=many"], ConfigCompositionException),
        (["seeding=sometimes"], ConfigCompositionException),
        (["unknown_key=1"], ConfigCompositionException),
        
    ],
)
def test_hydra_refuses_unknown_options_keys_and_types(overrides, exception):
    with pytest.raises((exception, ValidationError)):
        compose_cfg(overrides)


@pytest.mark.parametrize(
    "overrides,key_and_value",
    [
        (["k=-1"], "k=-1"),
        (["env=bit_flip", "env.n_bits=0"], "env.n_bits=0"),
        (["algo=dqn", "noise=none"], "fetch_reach"),  # DQN on a continuous-action env
        (["algo=ddpg", "env=bit_flip", "env.continuous=false"], "env.continuous=False"),  # and the reverse
        (["env.id=FetchNowhere-v9"], "env.id='FetchNowhere-v9'"),
        (["algo=dqn", "env=bit_flip"], "noise='gaussian'"),
        (["algo.policy_delay=2"], "algo.policy_delay=2"),
        (["budget.epochs=0"], "budget.epochs=0"),
        (["noise.random_eps=1.5"], "noise.random_eps=1.5"),
        (["algo.gamma=1.0"], "algo.gamma=1.0"),
        (["buffer.size=10"], "buffer.size=10"),
    ],
)
def test_validation_names_key_value_and_allowed(overrides, key_and_value):
    with pytest.raises(ConfigError) as err:
        typed_cfg(overrides)
    message = str(err.value)
    assert key_and_value in message
    assert "allowed" in message or "use " in message


def test_run_name_always_carries_the_seed():
    assert run_name("", 3) == "seed=3"
    assert run_name("buffer=her,strategy=final", 0) == "buffer=her,strategy=final,seed=0"
    assert run_name("buffer=her", 0) != run_name("buffer=her", 1)


@pytest.mark.parametrize(
    "args,needle",
    [
        (["k=-1"], "k=-1"),
        (["buffer=nope"], "buffer/nope"),
        (["env=bit_flip", "env.n_bits=0"], "env.n_bits=0"),
    ],
)
def test_cli_refuses_bad_input_before_training(tmp_path, args, needle):
    result = run_cli([*args, f"hydra.run.dir={tmp_path}/run"], cwd=tmp_path, timeout=120)
    assert result.returncode != 0
    assert needle in result.stderr
    assert not list(tmp_path.rglob("metrics.csv")) and not list(tmp_path.rglob("run.json"))


@pytest.mark.parametrize("override", ["+algo.unknown_key=1", "+extra=2", "+budget.epoch=3"])
def test_keys_added_with_plus_are_refused(override):
    with pytest.raises(ConfigError, match="is not a herlab config key"):
        typed_cfg([override])
