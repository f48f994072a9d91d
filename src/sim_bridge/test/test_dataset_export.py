"""Data set export: files, no pickles, labels consistent with the scenes."""
import json

import numpy as np
import pytest

from sim_bridge.dataset_export import export, load_cloud, main, parse_int_ranges
from sim_bridge.scene_format import PART_LABELS, load_scene


def test_parse_int_ranges():
    assert parse_int_ranges('0-3,7') == [0, 1, 2, 3, 7]
    assert parse_int_ranges('5') == [5]
    for bad in ('3-1', 'a', '-2', '1,,2'):
        with pytest.raises(ValueError, match='seeds'):
            parse_int_ranges(bad)


def test_export_writes_scenes_and_labelled_clouds(tmp_path):
    index = export(tmp_path, ['living_room'], [1], [0, 1], width=96, height=72, voxel_m=0.05,
                   n_turn=3, corners=False)
    assert [e['scene_id'] for e in index['scenes']] == ['living_room_seed1_arr0',
                                                        'living_room_seed1_arr1']
    on_disk = json.loads((tmp_path / 'index.json').read_text())
    assert on_disk['scenes'] == index['scenes']
    entry = index['scenes'][0]
    scene = load_scene(tmp_path / entry['scene_file'])
    cloud = load_cloud(tmp_path / entry['cloud_file'])
    assert list(cloud['label_names']) == list(PART_LABELS)
    n = len(cloud['points'])
    assert n == entry['n_points'] > 100
    assert cloud['points'].dtype == np.float32 and cloud['labels'].dtype == np.uint16
    names = list(cloud['instance_names'])
    cats = list(cloud['instance_categories'])
    assert names[0] == 'floor' and cats[0] == 'floor'
    # Every labelled point's part label is one of its instance's part labels.
    for k in np.unique(cloud['instances']):
        labels = {PART_LABELS[v] for v in np.unique(cloud['labels'][cloud['instances'] == k])}
        name = names[k]
        if name == 'floor' or name.startswith('wall_'):
            assert labels == {cats[k]}
        else:
            item = scene.item(name)
            assert cats[k] == item.category
            assert labels <= {p.label for p in item.parts}
    text = (tmp_path / entry['scene_file']).read_text() + (tmp_path / 'index.json').read_text()
    assert 'site' not in text


def test_load_cloud_refuses_other_files(tmp_path):
    np.savez(tmp_path / 'x.npz', points=np.zeros((2, 3)))
    with pytest.raises(ValueError, match='missing'):
        load_cloud(tmp_path / 'x.npz')


def test_command_line_rejects_bad_arguments(tmp_path, capsys):
    with pytest.raises(SystemExit):
        main(['--out', str(tmp_path), '--seeds', '4-2'])
    assert 'seeds' in capsys.readouterr().err
    with pytest.raises(ValueError, match='garage'):
        export(tmp_path, ['garage'], [0], [0])


def test_export_is_deterministic_by_seed(tmp_path):
    kwargs = dict(width=64, height=48, voxel_m=0.05, n_turn=2, corners=False)
    export(tmp_path / 'a', ['bedroom'], [2], [1], noise_seed=3, **kwargs)
    export(tmp_path / 'b', ['bedroom'], [2], [1], noise_seed=3, **kwargs)
    export(tmp_path / 'c', ['bedroom'], [2], [1], noise_seed=4, **kwargs)
    name = 'clouds/bedroom_seed2_arr1.npz'
    a, b, c = (load_cloud(tmp_path / d / name) for d in 'abc')
    for key in ('points', 'rgb', 'labels', 'instances'):
        np.testing.assert_array_equal(a[key], b[key])
    assert (tmp_path / 'a/scenes/bedroom_seed2_arr1.json').read_text() == \
        (tmp_path / 'b/scenes/bedroom_seed2_arr1.json').read_text()
    same_shape = a['points'].shape == c['points'].shape
    assert not same_shape or not np.array_equal(a['points'], c['points'])
