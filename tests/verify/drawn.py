"""Trial configs drawn from a properties file's `given:` space, as the estimate draws them."""

from __future__ import annotations

from proactive_hri.config.source import parse_yaml
from proactive_hri.runtime.config import trial_config_from
from proactive_hri.runtime.paths import behaviours_dir
from proactive_hri.runtime.verify import load_properties
from proactive_hri.runtime.verify.sampling import Sampler
from proactive_hri.runtime.verify.scenario import trial_text


def drawn_configs(folder, name: str, text: str, seed: int, count: int):
    """(the properties file, its scenarios, their trial configs): `text` (a `{chart}` in it is
    hard's path) written to folder/name, `count` scenarios drawn under `seed`."""
    path = folder / name
    path.write_text(text.format(chart=behaviours_dir() / "hard.yaml"))
    pf = load_properties(path)
    sampler = Sampler(pf.space, folder)
    at = folder / "scenario.yaml"
    scenarios = [sampler.draw(seed, i) for i in range(count)]
    configs = [trial_config_from(parse_yaml(trial_text(s, str(pf.chart.resolve()), f"t{i}", at=at), str(at)), at)
               for i, s in enumerate(scenarios)]
    return pf, scenarios, configs
