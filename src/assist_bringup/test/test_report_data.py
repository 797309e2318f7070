"""The report's measured graph runs come from their data file, with its source."""
import yaml

from assist_bringup.report import planner_latency


def test_graph_runs_table_is_the_data_file():
    lines = planner_latency.graph_runs()
    data = yaml.safe_load((planner_latency.Path(str(planner_latency.resources.files('assist_bringup.report')))
                           / 'data' / planner_latency.GRAPH_RUNS_FILE).read_text())
    rows = [line for line in lines if line.startswith('| `')]
    assert len(rows) == len(data['runs']) > 0
    assert all(f"`{r['command']}`" in row for r, row in zip(data['runs'], rows))
    assert ' '.join(data['source'].split()) in '\n'.join(lines)


def test_no_runs_no_table(tmp_path):
    f = tmp_path / 'runs.yaml'
    f.write_text('source: none measured\nruns: []\n')
    assert planner_latency.graph_runs(f) == []
    f.write_text(yaml.safe_dump({'source': 'one machine', 'runs': [
        {'command': 'assist run feeding', 'prediction': 'on', 'succeeded': '1 / 1', 'clearance_mm': '5',
         'arm_clearance_mm': '3'}]}))
    lines = planner_latency.graph_runs(f)
    assert lines[1].strip() == 'one machine'
    assert lines[-1] == '| `assist run feeding` | on | 1 / 1 | 5 | 3 |  |'
