"""`proactive intent collect | train | evaluate | regenerate`.

    proactive intent collect [specs/intent/train.yaml] [--out out/intent/dataset]
    proactive intent train [--data out/intent/dataset] [--out out/intent/model.json]
    proactive intent evaluate [--model out/intent/model.json | default] [--data ...] [--json] [--plot PNG]
    proactive intent regenerate [--check]      # the shipped default model, from the shipped protocol
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from proactive_hri.config.wording import counted

from .errors import UserError
from .kinds import expect_kind
from .outputs import distinct, image_formats, own_folder, writable_file

# Each handler imports its command's modules when it runs: a command loads only what it needs.

DATA = Path("out/intent/dataset")
MODEL = Path("out/intent/model.json")
PLOT = Path("out/intent/lda.png")
DEFAULT_DATA = Path("out/intent/default-dataset")


def default_protocol() -> Path:
    from ..paths import specs_dir

    return specs_dir() / "intent" / "train.yaml"


def add_arguments(p: argparse.ArgumentParser) -> None:
    sub = p.add_subparsers(dest="intent_command", required=True, metavar="STEP")
    c = sub.add_parser("collect", help="run the protocol's trials and save the annotated dataset")
    c.add_argument("protocol", nargs="?", help="protocol file (default: the shipped specs/intent/train.yaml)")
    c.add_argument("--out", default=str(DATA), help=f"dataset directory (default: {DATA})")
    c.add_argument("--quiet", action="store_true", help="no line per trial")
    t = sub.add_parser("train", help="fit the LDA on the dataset's train trials and save the model")
    t.add_argument("--data", default=str(DATA), help=f"dataset directory (default: {DATA})")
    t.add_argument("--out", default=str(MODEL), help=f"model file (default: {MODEL})")
    e = sub.add_parser("evaluate", help="accuracy, confusion, recall, latency per split, and the LDA plot")
    e.add_argument("--model", default=str(MODEL), help=f"model file, or `default` for the shipped one (default: {MODEL})")
    e.add_argument("--data", default=str(DATA), help=f"dataset directory (default: {DATA})")
    e.add_argument("--json", action="store_true", help="print the scores as one JSON object")
    e.add_argument("--plot", default=str(PLOT), help=f"LDA plot file, '' for none (default: {PLOT})")
    r = sub.add_parser("regenerate", help="collect the shipped protocol, train, and write the shipped default model")
    r.add_argument("--data", default=str(DEFAULT_DATA), help=f"dataset directory (default: {DEFAULT_DATA})")
    r.add_argument("--check", action="store_true", help="compare with the shipped model instead of writing it (exit 1 if it differs)")


def _progress(quiet: bool):
    return None if quiet else (lambda line: print(line, flush=True))


def _collect(args) -> int:
    from ..study.collect import collect

    if args.protocol:
        expect_kind(args.protocol, "protocol", "intent collect")
    protocol = args.protocol or default_protocol()
    _dataset_folder(args.out, "--out", protocol)
    dataset = collect(protocol, args.out, _progress(args.quiet))
    counts = {s: len(dataset.trial_index(s)) for s in ("train", "test", "active")}
    print(f"dataset: {counted(len(dataset.trials), 'trial')} ({counts['train']} train, {counts['test']} test, {counts['active']} active), "
          f"{len(dataset.samples)} samples at {dataset.rate:g} Hz -> {args.out}")
    return 0


DATASET_FILES = ("dataset.json", "samples.npz", "protocol.yaml")  # what `collect` writes, beside trials/


def _dataset_folder(name: str, flag: str, protocol) -> None:
    """`name` can take a collected dataset: new, empty or a dataset (collect replaces its trials/),
    and the protocol is not one of the files collect writes there."""
    folder = own_folder(name, flag, "dataset.json", "an intent dataset")
    distinct({flag: folder / "protocol.yaml"}, {"PROTOCOL": protocol})
    if (folder / "trials").is_symlink() or (folder / "trials").exists() and not (folder / "trials").is_dir():
        raise UserError(f"{flag} {name}: its trials is not a folder of collect's own (a symlink or a file); remove it")
    trials = (folder / "trials").resolve()
    if trials in Path(protocol).resolve().parents:
        raise UserError(f"{flag} {name}: the protocol {protocol} is in {trials}, which collect replaces")


def _train(args) -> int:
    from ..intent.dataset import Dataset
    from ..intent.train import train

    writable_file(args.out, "--out", ("json",), made_parents=True)
    distinct({"--out": args.out}, [("--data", Path(args.data) / name) for name in DATASET_FILES])
    model = train(Dataset.load(args.data))
    model.save(args.out)
    acc = {split: _pct((model.scores.get(split) or {}).get("accuracy")) for split in ("train", "test")}
    print(f"model -> {args.out}: {len(model.coef[0])} features, {model.n_goals} goals; "
          f"accuracy {acc['train']} on train, {acc['test']} on test trials")
    return 0


def _pct(v) -> str:
    return "n/a" if v is None else f"{v:.2%}"


def _evaluate(args) -> int:
    from ..intent.dataset import Dataset
    from ..intent.evaluate import evaluate
    from ..intent.factory import DEFAULT_MODEL
    from ..intent.model import load_model

    if args.model != "default":
        expect_kind(args.model, "intent model", "intent evaluate --model", "--model")
    model = load_model(DEFAULT_MODEL if args.model == "default" else args.model)
    if args.plot:
        writable_file(args.plot, "--plot", image_formats(), made_parents=True)
        distinct({"--plot": args.plot}, [("--model", DEFAULT_MODEL if args.model == "default" else args.model),
                                         *(("--data", Path(args.data) / name) for name in DATASET_FILES)])
    dataset = Dataset.load(args.data)
    stable = float((dataset.protocol.get("evaluation") or {}).get("stable_time", 0.2))
    scores = evaluate(model, dataset, stable_time=stable)
    if args.plot:
        from ..intent.plot import plot_lda

        scores["plot"] = str(plot_lda(model, dataset, args.plot, scores))
    if args.json:
        print(json.dumps(scores))
        return 0
    print(f"model {args.model}, dataset {args.data}; stable label = {stable:g} s, idle below {scores['settings']['idle_force_N']:g} N")
    print(f"{'split':18s} {'trials':>6s} {'samples':>8s} {'accuracy':>9s} {'runtime':>8s} {'latency':>8s} {'from intent':>11s}  recall per goal")
    for split, s in scores.items():
        if split in ("settings", "plot"):
            continue
        latency, from_intent = (("n/a" if v is None else f"{v:.3f}s") for v in (s["median_latency_s"], s["median_latency_from_intent_s"]))
        recall = " ".join(f"{g} {_pct(r)}" for g, r in s["recall"].items())
        print(f"{split:18s} {s['trials']:6d} {s['samples']:8d} {_pct(s['accuracy']):>9s} {_pct(s['runtime_accuracy']):>8s} {latency:>8s} {from_intent:>11s}  {recall}"
              + (f"  unrecognised: {', '.join(s['unrecognised'])}" if s["unrecognised"] else ""))
    for split in ("test", "active"):
        if split in scores:
            print(f"confusion ({split}; rows true g1.., columns decided): {scores[split]['confusion']}")
    print("paper: 93.47 % test accuracy" + (f"; plot -> {scores['plot']}" if "plot" in scores else ""))
    return 0


def _regenerate(args) -> int:
    from ..intent.factory import DEFAULT_MODEL
    from ..intent.model import REPRODUCTION_RTOL, largest_difference
    from ..intent.train import train
    from ..study.collect import collect

    _dataset_folder(args.data, "--data", default_protocol())
    dataset = collect(default_protocol(), args.data, None)
    model = train(dataset)
    if args.check:
        shipped = json.loads(DEFAULT_MODEL.read_text(encoding="utf-8")) if DEFAULT_MODEL.is_file() else None
        diff = largest_difference(shipped, json.loads(model.to_json()))
        if diff is None or diff[1] <= REPRODUCTION_RTOL:
            print(f"{DEFAULT_MODEL}: identical to a fresh regeneration" + (f" (up to rounding: {diff[1]:.1e} at {diff[0]})" if diff else ""))
            return 0
        print(f"{DEFAULT_MODEL}: DIFFERS from a fresh regeneration (most at {diff[0]}: relative {diff[1]:.3g})")
        return 1
    model.save(DEFAULT_MODEL)
    print(f"default model -> {DEFAULT_MODEL}: test accuracy {_pct((model.scores.get('test') or {}).get('accuracy'))}")
    return 0


def run(args) -> int:
    steps = {"collect": _collect, "train": _train, "evaluate": _evaluate, "regenerate": _regenerate}
    return steps[args.intent_command](args)

