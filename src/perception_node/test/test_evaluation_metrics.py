import numpy as np
import pytest

from perception_node.evaluation.baselines import dbscan_segmentation
from perception_node.evaluation.metrics import (SegmentationScores, add, part_recall, rates,
                                                score)


def test_perfect_segmentation_is_all_correct():
    parts = np.repeat([0, 1, 2], 300)
    s = score(parts + 10, parts, min_part_points=100)
    assert (s.parts, s.correct, s.over, s.under, s.missed) == (3, 3, 0, 0, 0)
    assert (s.segments, s.pure, s.noise) == (3, 3, 0)
    assert rates(s)['coverage'] == 1.0


def test_over_under_missed_and_purity_by_hand():
    # Part 0 (400 points) split in two halves; parts 1 and 2 (300 each)
    # merged into one segment; part 3 (300) in segments of 100, 100 and 50
    # points (50 unlabelled): 250 / 300 >= 0.8 covered, so over-segmented.
    parts = np.repeat([0, 1, 2, 3], [400, 300, 300, 300])
    labels = np.concatenate([np.repeat([0, 1], 200), np.full(600, 2),
                             np.repeat([3, 4, 5], 100)])
    labels[-50:] = -1
    s = score(labels, parts, min_part_points=100)
    assert s.parts == 4
    assert s.over == 2                        # parts 0 and 3
    assert s.under == 2                       # parts 1 and 2
    assert s.missed == 0 and s.correct == 0
    assert s.segments == 6
    assert s.pure == 5                        # all but the merged segment
    assert s.labelled_points == 1250 and s.valid_points == 1300


def test_missed_part_and_noise_segment():
    parts = np.repeat([0, 1], [500, 500])
    labels = np.full(1000, -1)
    labels[:500] = 0
    labels[500:700] = 1
    labels[700:760] = 2
    s = score(labels, parts, min_part_points=100)
    assert (s.correct, s.missed) == (1, 1)
    # Segments 1 and 2 are pure but together cover only 260 / 500 of part 1.
    assert s.noise == 2


def test_small_parts_are_not_scored_and_scores_add_up():
    parts = np.repeat([0, 1], [500, 20])
    s = score(np.zeros(520, int), parts, min_part_points=100)
    assert s.parts == 1 and s.correct == 1
    total = add(s, s)
    assert isinstance(total, SegmentationScores) and total.parts == 2


def test_score_rejects_bad_input():
    with pytest.raises(ValueError, match='labels'):
        score(np.zeros(3, int), np.zeros(4, int))
    with pytest.raises(ValueError, match='tolerance'):
        score(np.zeros(3, int), np.zeros(3, int), tolerance=0.4)
    with pytest.raises(ValueError, match='purity'):
        score(np.zeros(3, int), np.zeros(3, int), purity=0.0)


def test_part_recall_counts_each_part_s_own_segments_by_hand():
    # part 0 (400 points): two pure halves, 50 points unlabelled; part 1 (300): only inside a
    # segment that is half part 2, so lost; part 2 (300): that segment is not its either
    parts = np.repeat([0, 1, 2], [400, 300, 300])
    labels = np.concatenate([np.repeat([0, 1], [200, 150]), np.full(50, -1), np.full(600, 2)])
    got = part_recall(labels, parts)
    assert got == {0: (400, 2, 350 / 400), 1: (300, 0, 0.0), 2: (300, 0, 0.0)}
    assert part_recall(labels, parts, purity=0.5)[1] == (300, 1, 1.0)
    with pytest.raises(ValueError, match='labels, parts'):
        part_recall(labels[:-1], parts)
    with pytest.raises(ValueError, match='purity'):
        part_recall(labels, parts, purity=1.5)


def test_dbscan_baseline_separates_distant_clusters():
    rng = np.random.default_rng(0)
    a = rng.uniform(0, 0.3, (2000, 3))
    b = rng.uniform(0, 0.3, (2000, 3)) + [2.0, 0.0, 0.0]
    pts = np.concatenate([a, b, np.full((10, 3), np.nan)])
    labels = dbscan_segmentation(pts, voxel_size_m=0.02, eps_m=0.05, min_points=5,
                                 min_segment_size=100)
    assert labels.shape == (4010,)
    assert len(np.unique(labels[:2000])) == 1 and len(np.unique(labels[2000:4000])) == 1
    assert labels[0] != labels[2000] and np.all(labels[-10:] == -1)
    with pytest.raises(ValueError, match='points'):
        dbscan_segmentation(np.zeros((4, 2)))
