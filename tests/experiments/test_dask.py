"""The Dask executor gives the same rows as the local one."""
import pytest

distributed = pytest.importorskip("distributed")

from uavdaa.experiments.campaign import intruder_ring_campaign, run_campaigns  # noqa: E402
from uavdaa.experiments.dask_executor import DaskExecutor  # noqa: E402
from uavdaa.experiments.store import TIMING_COLUMNS  # noqa: E402


def _det(df):
    return df[[c for c in df.columns if c not in TIMING_COLUMNS]].reset_index(drop=True)


def test_dask_local_cluster_matches_local_executor_row_for_row(tmp_path):
    c = intruder_ring_campaign("head-on", 4, methods=("dgc",), seed=9, name="dask")
    local = run_campaigns(c, tmp_path / "local", workers=1)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None,
                                  silence_logs=50) as cluster, distributed.Client(cluster) as client:
        ex = DaskExecutor(client)
        on_dask = run_campaigns(c, tmp_path / "dask", executor=ex)
    assert on_dask.flown == local.flown == 8
    assert _det(on_dask.results).equals(_det(local.results))
    assert _det(on_dask.reference).equals(_det(local.reference))
