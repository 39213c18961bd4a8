#!/usr/bin/env python3
"""ctest results_render_test: every bench/results/*.json renders (its title, each table's caption,
every row's cells appear in the page), docs/results.md and the README's generated index are exactly
what render.py makes of the files today (a figure changed in JSON but not re-rendered fails here),
and a malformed file is refused with an error naming the file, the field and the bad value."""
import json
import sys
import tempfile
import unittest
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import render  # noqa: E402

GOOD = {"id": "x", "title": "T | pipe", "command": "c", "date": "2026-12-17T04:39:41Z",
        "commit": "797fdf1", "host": "h", "uml": True,
        "tables": [{"caption": "cap", "columns": ["a", "b"], "rows": [["r1", 1.5], ["r|2", 3]]}],
        "notes": ["n"]}


class RenderTest(unittest.TestCase):
    def test_every_result_file_renders(self):
        files = sorted(render.DEFAULT_RESULTS.glob("*.json"))
        self.assertGreater(len(files), 0, "no result files in bench/results")
        page = render.render_dir(render.DEFAULT_RESULTS)
        for p in files:
            r = render.load(p)
            self.assertIn(f"## {r['title']}\n", page, p.name)
            self.assertIn(f"commit `{r['commit']}`", page, p.name)
            for t in r["tables"]:
                self.assertIn(t["caption"] + ":", page, p.name)
                for row in t["rows"]:
                    line = "| " + " | ".join(render.cell(c) for c in row) + " |"
                    self.assertIn(line, page, f"{p.name}: {row}")

    def test_page_is_up_to_date(self):
        self.assertEqual(render.main(["--check"]), 0,
                         "docs/results.md or the README's index differs from "
                         "bench/results/*.json: run tools/results/render.py")

    def test_readme_index_links_every_result(self):
        results = render.load_dir(render.DEFAULT_RESULTS)
        readme = render.DEFAULT_README.read_text(encoding="utf-8")
        for r in results:
            self.assertIn(f"[{r['title']}](docs/results.md#{render.anchor(r['title'])})", readme)
        text = "x\n<!-- results:begin -->\nold\n<!-- results:end -->\ny\n"
        self.assertEqual(render.with_index(text, [GOOD]),
                         "x\n<!-- results:begin -->\n- [T | pipe](docs/results.md#t--pipe) (UML)\n"
                         "<!-- results:end -->\ny\n")
        with self.assertRaises(render.ResultError):
            render.with_index("no markers", [GOOD])

    def test_cells_and_uml_label(self):
        page = render.render([GOOD])
        self.assertIn("| r\\|2 | 3 |", page)  # a pipe in a cell does not split the column
        self.assertIn("| r1 | 1.5 |", page)
        self.assertIn("**UML.** 2026-12-17, commit `797fdf1`", page)

    def check_refused(self, change, field, value):
        with tempfile.TemporaryDirectory() as d:
            r = json.loads(json.dumps(GOOD))
            change(r)
            p = Path(d) / "x.json"
            p.write_text(json.dumps(r))
            with self.assertRaises(render.ResultError) as e:
                render.load(p)
            msg = str(e.exception)
            self.assertIn(str(p), msg)
            self.assertIn(field, msg)
            self.assertIn(repr(value), msg)

    def test_malformed_files_are_refused_by_name(self):
        self.check_refused(lambda r: r.pop("commit"), "commit", None)
        self.check_refused(lambda r: r.update(date="17.12.2026"), "date", "17.12.2026")
        self.check_refused(lambda r: r.update(date="2026-12-17T05:00:00+01:00"), "date",
                           "2026-12-17T05:00:00+01:00")
        self.check_refused(lambda r: r.update(uml="no"), "uml", "no")
        self.check_refused(lambda r: r.update(id="y"), "id", "y")
        self.check_refused(lambda r: r["tables"][0]["rows"].append(["only one"]),
                           "tables[0].rows[2]", ["only one"])


if __name__ == "__main__":
    unittest.main()
