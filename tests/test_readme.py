"""The README is the front door: short, the two commands first, its headline table what the
evaluation files say (``python -m zagi.headline --update README.md``), and every relative
link of it and of docs/*.md pointing at a file that exists."""

import json
import re
from pathlib import Path

import pytest

from zagi import headline
from zagi.metrics import format_rate

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"

# [text](target) and ![alt](target), an optional "title" after the target.
LINK = re.compile(r"!?\[[^\]]*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")


def results_paths() -> dict[str, Path]:
    return {airframe: ROOT / path for airframe, path in headline.DEFAULT_RESULTS.items()}


def test_the_readme_is_short_and_names_the_two_commands_first():
    lines = README.read_text().splitlines()
    assert len(lines) <= 150, f"README.md has {len(lines)} lines"
    head = "\n".join(lines[:15])
    assert "make demo" in head and "make test" in head


def test_the_headline_table_is_what_the_evaluation_files_say():
    paths = results_paths()
    missing = [str(p) for p in paths.values() if not p.is_file()]
    assert not missing, f"missing evaluation files: {missing}"
    assert headline.table_in(README.read_text()) == headline.headline_table(paths), (
        "the README's headline table is stale: run python -m zagi.headline --update README.md")


def test_the_headline_table_has_every_airframe_and_policy_at_4_m_s():
    paths = results_paths()
    table = headline.headline_table(paths).splitlines()
    assert table[0] == "| airframe | policy | calm, 4 m/s | light, 4 m/s | moderate, 4 m/s |"
    rows = [line.strip("|").split(" | ") for line in table[2:]]
    expected = []
    for airframe, path in paths.items():
        results = json.loads(path.read_text())
        cells = {c["turbulence"]: c for c in results["cells"] if c["crosswind"] == 4.0}
        for policy in results["policies"]:
            expected.append([airframe, policy] + [
                format_rate(round(r["success_rate"] * r["episodes"]), r["episodes"]).replace("%", " %")
                for r in (cells[t]["policies"][policy] for t in ("none", "light", "moderate"))])
    assert [[c.strip() for c in row] for row in rows] == expected


def test_update_rewrites_only_the_part_between_the_markers(tmp_path, capsys):
    readme = tmp_path / "README.md"
    readme.write_text(f"# title\n\nbefore\n{headline.BEGIN}\nold table\n{headline.END}\nafter\n")
    args = [f"--results=zagi={results_paths()['zagi']}"]
    assert headline.main([*args, "--update", str(readme)]) == 0
    once = readme.read_text()
    assert once.startswith(f"# title\n\nbefore\n{headline.BEGIN}\n\n| airframe |") and once.endswith(f"{headline.END}\nafter\n")
    assert "old table" not in once
    assert headline.main([*args, "--update", str(readme)]) == 0
    assert readme.read_text() == once  # a second run changes nothing
    assert headline.main(args) == 0
    assert capsys.readouterr().out == headline.table_in(once)
    readme.write_text("no markers\n")
    with pytest.raises(SystemExit) as exit_info:
        headline.main([*args, "--update", str(readme)])
    assert exit_info.value.code == 2


def _links(text: str) -> list[str]:
    """The link targets of Markdown ``text`` outside fenced code blocks and code spans."""
    text = re.sub(r"^(```|~~~).*?^\1", "", text, flags=re.M | re.S)
    text = re.sub(r"`[^`\n]*`", "", text)
    return LINK.findall(text)


def test_the_link_finder_sees_links_and_skips_code():
    text = "[a](docs/a.md) ![b](b.png \"t\") `[c](c.md)`\n```\n[d](d.md)\n```\n[e](https://x.org) [f](#g)"
    assert _links(text) == ["docs/a.md", "b.png", "https://x.org", "#g"]


@pytest.mark.parametrize("page", [README, *sorted((ROOT / "docs").glob("*.md"))], ids=lambda p: p.name)
def test_every_relative_link_points_to_a_file(page):
    broken = []
    for target in _links(page.read_text()):
        if re.match(r"^[a-z][a-z0-9+.-]*:", target, flags=re.I) or target.startswith("#"):
            continue  # http(s), mailto and the like; anchors in the same page
        path = target.split("#", 1)[0]
        if not (page.parent / path).exists():
            broken.append(target)
    assert broken == [], f"{page.relative_to(ROOT)}: links to missing files: {broken}"
