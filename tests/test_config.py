"""The config schema: every option composes; every bad value is refused before work starts, naming key and value."""

from __future__ import annotations

import pytest
from hydra.errors import ConfigCompositionException, MissingConfigException
from omegaconf.errors import ValidationError

from omegaconf import OmegaConf

from herlab.config import ConfigError, Seeding, from_saved, run_name

from conftest import GROUPS, REPO, compose_cfg, group_options, run_cli, typed_cfg

# Options that need a partner from another group to make a valid run.
PARTNERS = {("algo", "dqn"): ["env=bit_flip"]}


def test_every_group_has_options():
    for group in GROUPS:
        assert group_options(group), f"conf/{group} has no options"
    assert group_options("algo") == ["ddpg", "dqn", "td3"]
    assert group_options("buffer") == ["her", "hgr", "per", "uniform"]
    assert group_options("strategy") == ["episode", "final", "future", "random"]
    assert group_options("noise") == ["gaussian", "none", "ou"]
    assert group_options("budget") == ["bitflip", "default", "her_2017", "hgr", "paper", "tiny"]
    assert len(group_options("env")) == 9
    assert group_options("logger") == ["none", "tensorboard", "wandb"]
    assert group_options("search") == ["ddpg_fetch_push"]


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
        50, 2, 40, 256, 20,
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
        # each option has only its own keys (a schema per option), so Hydra refuses the keys of other options
        (["algo=ddpg", "algo.max_grad_norm=1"], ConfigCompositionException),
        (["algo=td3", "algo.max_grad_norm=1"], ConfigCompositionException),
        (["algo=dqn", "env=bit_flip", "algo.action_l2=1"], ConfigCompositionException),
        (["algo=dqn", "env=bit_flip", "algo.policy_delay=2"], ConfigCompositionException),
        (["algo=ddpg", "algo.policy_delay=2"], ConfigCompositionException),
        (["noise=none", "noise.sigma=0.1"], ConfigCompositionException),
        (["noise=none", "noise.theta=0.1"], ConfigCompositionException),
        (["noise=gaussian", "noise.dt=0.1"], ConfigCompositionException),
        (["buffer=her", "buffer.alpha=0.5"], ConfigCompositionException),
        (["buffer=uniform", "buffer.beta0=0.5"], ConfigCompositionException),
        (["buffer=her", "buffer.eps=0.1"], ConfigCompositionException),
        (["buffer=per", "buffer.alpha_pair=0.5"], ConfigCompositionException),
        (["env=fetch_push", "env.n_bits=5"], ConfigCompositionException),
        (["env=bit_flip", "env.sparse=false"], ConfigCompositionException),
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
        (["algo=dqn"], "fetch_reach"),  # DQN on a continuous-action env
        (["algo=ddpg", "env=bit_flip", "env.continuous=false"], "env.continuous=False"),  # and the reverse
        (["env.id=FetchNowhere-v9"], "env.id='FetchNowhere-v9'"),
        (["algo=dqn", "env=bit_flip", "noise=gaussian"], "noise='gaussian'"),
        (["algo=td3", "algo.policy_delay=0"], "algo.policy_delay=0"),
        (["budget.epochs=0"], "budget.epochs=0 is not allowed"),  # not objective_epochs, which follows from it
        (["torch_threads=1000000"], "torch_threads=1000000"),  # torch segfaulted
        (["buffer=per", "buffer.alpha=1e6"], "buffer.alpha=1000000.0"),
        (["buffer=hgr", "buffer.alpha_pair=nan"], "buffer.alpha_pair=nan"),
        (["noise.random_eps=1.5"], "noise.random_eps=1.5"),
        (["algo.gamma=1.0"], "algo.gamma=1.0"),
        (["buffer.size=10"], "buffer.size=10"),
        (["seed=-1"], "seed=-1"),
        (["seed=4294967296"], "seed=4294967296"),
        (["algo=dqn", "env=bit_flip", "algo.max_grad_norm=-1"], "algo.max_grad_norm=-1.0"),
        (["algo.clip_obs=-1"], "algo.clip_obs=-1.0"),
        (["algo.norm_clip=-1"], "algo.norm_clip=-1.0"),
        (["algo.norm_eps=-0.01"], "algo.norm_eps=-0.01"),
        (["algo.action_l2=-1"], "algo.action_l2=-1.0"),
        (["algo.normalizer_update=sometimes"], "algo.normalizer_update='sometimes'"),
        (["algo=td3", "algo.target_policy_noise=-0.2"], "algo.target_policy_noise=-0.2"),
        (["algo=td3", "algo.target_noise_clip=-0.5"], "algo.target_noise_clip=-0.5"),
        (["noise=ou", "noise.theta=-0.15"], "noise.theta=-0.15"),
        (["noise=ou", "noise.dt=0"], "noise.dt=0.0"),
        (["noise=ou", "noise.parameterization=other"], "noise.parameterization='other'"),
        (["noise.sigma=inf"], "noise.sigma=inf"),
        (["noise=ou", "noise.sigma=nan"], "noise.sigma=nan"),
        (["buffer=per", "buffer.eps=inf"], "buffer.eps=inf"),
        (["buffer=hgr", "buffer.eps=0"], "buffer.eps=0.0"),
        (["buffer=hgr", "buffer.original_goal=never"], "buffer.original_goal='never'"),
        (["buffer=hgr", "buffer.weight_norm=local"], "buffer.weight_norm='local'"),
        (["buffer=per", "buffer.new_priority=mean"], "buffer.new_priority='mean'"),
        (["buffer=per", "buffer.alpha=0", "buffer.new_priority=td"], "buffer.new_priority='td'"),
        (["algo.learning_rate=inf"], "algo.learning_rate=inf"),
        (["algo.learning_rate=0"], "algo.learning_rate=0.0"),
        (["buffer=uniform", "k=8"], "k=8"),
        (["buffer=uniform", "strategy=final"], "strategy='final'"),
        (["env=fetch_push", "env.sparse=false"], "env.sparse=False"),
        (["env=fetch_push_dense", "env.sparse=true"], "env.sparse=True"),
        (["buffer.name=per"], "buffer.name='per'"),
        # values that a run would accept and then not use (two configs, one run)
        (["k=0"], "k=0"),
        (["k=0", "strategy=final"], "k=0"),
        (["buffer=per", "k=0", "strategy=final"], "strategy='final'"),
        (["k=100000000000000000000"], "k=100000000000000000000"),
        (["env.fixed_goal_seed=3"], "env.fixed_goal_seed=3"),
        (["algo.normalize=false", "algo.norm_clip=3"], "algo.norm_clip=3.0"),
        (["algo.normalize=false", "algo.norm_eps=0.1"], "algo.norm_eps=0.1"),
        (["algo.normalize=false", "algo.normalizer_update=episode"], "algo.normalizer_update='episode'"),
        (["buffer=hgr", "strategy=random", "buffer.alpha_pair=0.3"], "buffer.alpha_pair=0.3"),
        (["buffer=hgr", "strategy=random", "buffer.beta0_pair=0.7"], "buffer.beta0_pair=0.7"),
        (["buffer=hgr", "buffer.alpha_pair=0", "buffer.beta0_pair=0.7"], "buffer.beta0_pair=0.7"),
        (["algo=td3", "algo.target_policy_noise=0", "algo.target_noise_clip=0.1"], "algo.target_noise_clip=0.1"),
        (["algo=td3", "algo.target_noise_clip=0"], "algo.target_noise_clip=0.0"),
        (["buffer=per", "buffer.alpha=0", "buffer.beta0=0.7"], "buffer.beta0=0.7"),
        (["buffer=per", "buffer.alpha=0", "buffer.eps=0.01"], "buffer.eps=0.01"),
        (["buffer=hgr", "buffer.alpha=0", "buffer.beta0=0.7"], "buffer.beta0=0.7"),
        (["buffer=hgr", "buffer.alpha=0", "buffer.alpha_pair=0", "buffer.eps=0.01"], "buffer.eps=0.01"),
        (["buffer=hgr", "k=0", "buffer.original_goal=uniform"], "buffer.original_goal='uniform'"),
        (["buffer=hgr", "k=0", "buffer.original_goal=uniform", "strategy=episode", "buffer.alpha_pair=0.3"],
         "buffer.original_goal='uniform'"),
        (["algo.update_order=later"], "algo.update_order='later'"),
        (["algo.init=zeros"], "algo.init='zeros'"),
        (["buffer.overwrite=never"], "buffer.overwrite='never'"),
        (["budget.final_test_episodes=-1"], "budget.final_test_episodes=-1"),
        (["restart=sometimes"], "restart='sometimes'"),
        # sizes that could only end in an out-of-memory error are refused with what they would need
        (["buffer.size=1000000000000000"], "buffer.size=1000000000000000"),
        (["budget.batch_size=1000000000000"], "budget.batch_size=1000000000000"),
        (["algo=dqn", "env=bit_flip", "env.n_bits=1000000"], "env.n_bits=1000000"),
    ],
)
def test_validation_names_key_value_and_allowed(overrides, key_and_value):
    with pytest.raises(ConfigError) as err:
        typed_cfg(overrides)
    message = str(err.value)
    assert key_and_value in message
    assert "allowed" in message or "use " in message


@pytest.mark.parametrize("overrides", [
    ["env.fixed_goal=true", "env.fixed_goal_seed=3"],
    ["algo.normalize=false"],
    ["buffer=hgr", "strategy=random"],
    ["buffer=hgr", "buffer.alpha_pair=0"],
    ["algo=td3", "algo.target_policy_noise=0"],
    ["buffer=per", "k=0"],
    ["k=1000000"],
    ["algo=td3", "algo.target_noise_clip=0.01"],
    ["buffer=per", "buffer.alpha=0"],
    ["buffer=hgr", "buffer.alpha=0", "buffer.alpha_pair=0.5", "buffer.eps=0.01"],
    ["buffer=hgr", "k=0"],
    ["buffer=hgr", "k=1", "buffer.original_goal=uniform"],
])
def test_values_that_are_used_are_accepted(overrides):
    """The other side of each refusal above: the same keys where the run does use them."""
    typed_cfg(overrides)


def test_a_saved_config_without_the_added_keys_reads_as_before_them():
    """Runs saved before algo.update_order, algo.init, buffer.overwrite and budget.final_test_episodes existed
    trained critic first, with torch's initialisation, a ring buffer and no final test: from_saved says so."""
    saved = OmegaConf.to_container(compose_cfg(["budget=paper"]), resolve=True)
    for group, key in (("algo", "update_order"), ("algo", "init"), ("buffer", "overwrite"),
                       ("budget", "final_test_episodes")):
        del saved[group][key]
    old = from_saved(saved)
    assert (old.algo.update_order, old.algo.init, old.buffer.overwrite, old.budget.final_test_episodes) == (
        "critic_first", "torch", "oldest", 0)
    new = typed_cfg(["budget=paper"])
    assert (new.algo.update_order, new.algo.init, new.buffer.overwrite) == ("simultaneous", "xavier", "random")


def test_help_lists_every_option_and_no_schema_or_preset_plumbing():
    help_text = run_cli(["--help"], cwd=REPO).stdout
    listed = dict(line.split(": ", 1) for line in help_text.split("== Config groups (group=option) ==")[1]
                  .split("== Config ==")[0].strip().splitlines())
    expected = {group: ", ".join(group_options(group)) for group in GROUPS}
    expected["+search"] = ", ".join(group_options("search"))
    expected["+sweep"] = ", ".join(sorted(p.stem for p in (REPO / "sweeps").glob("*.yaml")))
    assert listed == expected
    assert "_schema" not in help_text and "preset_task" not in help_text


@pytest.mark.parametrize("overrides,needle", [
    (["env=bit_flip_schema"], "env.name has no value: env=... must name an option of conf/env"),
    (["k=${oc.env:HOME}"], "k is not allowed: While dereferencing interpolation"),
])
def test_schemas_and_bad_interpolations_are_refused_in_one_line(overrides, needle):
    with pytest.raises(ConfigError, match=None) as err:
        typed_cfg(overrides)
    assert needle in str(err.value)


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


def test_dqn_selects_no_noise_itself():
    cfg = typed_cfg(["algo=dqn", "env=bit_flip"])
    assert cfg.noise.name == "none" and cfg.noise.random_eps == 0.3


def test_uniform_takes_the_default_k_and_strategy():
    cfg = typed_cfg(["buffer=uniform"])
    assert (cfg.buffer.name, cfg.k, cfg.strategy.name) == ("uniform", 4, "future")


def test_memory_refusal_says_what_it_would_need():
    with pytest.raises(ConfigError, match=r"would need [0-9,.]+ GiB of memory .* this machine has"):
        typed_cfg(["algo=dqn", "env=bit_flip", "env.n_bits=1000000"])


def test_each_option_is_its_own_schema():
    from herlab import config

    assert type(typed_cfg(["buffer=hgr"]).buffer) is config.HGRConfig
    assert type(typed_cfg(["buffer=her"]).buffer) is config.HERConfig
    assert type(typed_cfg(["noise=ou"]).noise) is config.OUNoiseConfig
    assert type(typed_cfg(["algo=td3"]).algo) is config.TD3Config
    assert type(typed_cfg(["env=bit_flip"]).env) is config.BitFlipConfig
    assert type(typed_cfg(["env=fetch_slide"]).env) is config.FetchConfig


def _imports(module_path, package="herlab"):
    import ast

    tree = ast.parse(module_path.read_text())
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
            names.update(f"{node.module}.{a.name}" for a in node.names)
        elif isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
    return {n for n in names if n.startswith(f"{package}.") and (REPO / (n.replace(".", "/") + ".py")).exists()}


def _import_graph(package: str) -> dict:
    """Each module of ``package`` -> the modules of the same package it imports (at the top or inside functions)."""
    modules = {p.stem: p for p in (REPO / package).glob("*.py") if p.stem not in ("__init__", "__main__")}
    return {name: {i.split(".")[1] for i in _imports(path, package)} - {name} for name, path in modules.items()}


def _assert_no_circle(graph: dict) -> None:
    def visit(node, stack):
        assert node not in stack, f"import circle: {' -> '.join(stack + [node])}"
        for child in graph.get(node, ()):
            visit(child, stack + [node])

    for name in graph:
        visit(name, [])


def test_schema_module_imports_no_implementation_and_herlab_has_no_import_circle():
    graph = _import_graph("herlab")
    assert graph["config"] == set(), graph["config"]
    _assert_no_circle(graph)


def test_analysis_has_no_import_circle():
    """aggregate.py and figures.py once imported each other (inside functions, to get past the circle)."""
    graph = _import_graph("analysis")
    assert "aggregate" in graph["readme"] and "figures" in graph["aggregate"]
    _assert_no_circle(graph)