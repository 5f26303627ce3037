"""The parameter schema (core/parameters.py) and the command-line options generated from it."""

from __future__ import annotations

import argparse
import dataclasses

import pytest

from mocap_studio.cli.parameter_options import add_parameter_options, flag_of, parameters_from_args
from mocap_studio.core.errors import MocapInputError
from mocap_studio.core.parameters import AveragingParameters, check_value, parameter_field, parameter_fields


def parse(*argv, **options):
    parser = argparse.ArgumentParser(exit_on_error=False)
    add_parameter_options(parser, **options)
    return parameters_from_args(parser.parse_args(list(argv)), options.get("names"))


def test_every_field_has_an_option_and_a_valid_default():
    specs = parameter_fields()
    assert [s.name for s in specs] == [f.name for f in dataclasses.fields(AveragingParameters)]
    for spec in specs:
        assert spec.option.label and spec.option.description.strip(), spec.name
        check_value(spec, spec.default)
        if spec.kind in (int, float) and spec.default is not None:
            assert spec.option.minimum <= spec.default <= spec.option.maximum
    assert AveragingParameters() == AveragingParameters(**{s.name: s.default for s in specs})


@pytest.mark.parametrize(
    "values, words",
    [
        (dict(methods=()), "methods must be among la, na"),
        (dict(methods=("la", "xx")), "got la, xx"),
        (dict(channel_set="legs"), "channel_set must be one of all, paper16"),
        (dict(correction_tolerance=400.0), "between 1 and 359"),
        (dict(reference=-1), "reference must be between 1 and 9999, got 0"),  # in the user's count
        (dict(median_window=4), "odd"),
        (dict(dba_iterations=0), "between 1 and 1000"),
        (dict(dba_iterations=2.5), "whole number"),
        (dict(shared_variance="yes"), "shared_variance must be one of True, False"),
        (dict(dtw_window=-1), "between 0 and 100000"),
        (dict(lcac="always"), "lcac must be one of off, flagged, auto"),
        (dict(geodesic_threshold=-1.0), "between 0 and 180"),
        (dict(outlier_floor="ten"), "a number"),
    ],
)
def test_values_outside_the_schema_are_refused(values, words):
    with pytest.raises(ValueError, match=words):
        AveragingParameters(**values)


def test_json_round_trip_reads_earlier_key_names():
    parameters = AveragingParameters(methods=("na",), dba_iterations=12, dba_tolerance=1e-3, dtw_window=9)
    assert AveragingParameters.from_json(parameters.to_json()) == parameters
    old = {"methods": ["na"], "dba_max_iter": 12, "dba_tol": 1e-3, "dtw_window": 9, "unknown": 1}
    assert AveragingParameters.from_json(old) == parameters
    assert (
        AveragingParameters(dba_iterations=12.0).dba_iterations == 12
        and type(AveragingParameters(dba_iterations=12.0).dba_iterations) is int
    )
    assert hash(parameters.key()) == hash(AveragingParameters.from_json(old).key())
    assert parameters.key() != AveragingParameters().key()


def test_options_are_the_fields_with_their_defaults():
    assert parse() == AveragingParameters()
    every = parse(
        "--methods",
        "na",
        "--channel-set",
        "paper16",
        "--correction-tolerance",
        "100",
        "--rescaling-tolerance",
        "200",
        "--reference",
        "3",
        "--no-shared-variance",
        "--dba-iterations",
        "9",
        "--dba-tolerance",
        "0.01",
        "--dtw-window",
        "15",
        "--median-window",
        "7",
        "--outlier-factor",
        "2.5",
        "--outlier-floor",
        "5",
        "--geodesic-threshold",
        "20",
        "--lcac",
        "auto",
    )
    assert every == AveragingParameters(
        methods=("na",),
        channel_set="paper16",
        correction_tolerance=100.0,
        rescaling_tolerance=200.0,
        reference=2,
        shared_variance=False,
        dba_iterations=9,
        dba_tolerance=0.01,
        dtw_window=15,
        median_window=7,
        outlier_factor=2.5,
        outlier_floor=5.0,
        geodesic_threshold=20.0,
        lcac="auto",
    )
    assert [flag_of(s) for s in parameter_fields()][:3] == ["--methods", "--channel-set", "--correction-tolerance"]


def test_method_lists_and_groups():
    assert parse("--methods", "both").methods == ("la", "na")
    assert parse("--methods", "all").methods == ("la", "na", "la-rot", "na-rot")
    assert parse("--methods", "la,na-rot").methods == ("la", "na-rot")
    assert parse("--geodesic-threshold", "none").geodesic_threshold is None
    assert parse("--methods", "na,la").methods == ("na", "la")
    assert parse("--dtw-window", "none").dtw_window is None
    with pytest.raises(MocapInputError, match="unknown averaging method 'xx'"):
        parse("--methods", "la,xx")


def test_earlier_spellings_still_work_but_are_not_shown():
    assert parse("--method", "la", "--channels", "paper16", "--robust", "--window", "12") == AveragingParameters(
        methods=("la",), channel_set="paper16", shared_variance=False, dtw_window=12
    )
    parser = argparse.ArgumentParser()
    add_parameter_options(parser)
    shown = parser.format_help()
    for old in ("--method ", "--channels", "--robust", "--window"):
        assert old not in shown
    assert "--shared-variance, --no-shared-variance" in shown and "(1–9999; default: 1)" in shown


def test_a_value_out_of_range_names_the_option():
    with pytest.raises(MocapInputError, match="^--median-window must be an odd number, got 4$"):
        parse("--median-window", "4")
    with pytest.raises(MocapInputError, match="^--reference must be between 1 and 9999, got 0$"):
        parse("--reference", "0")


def test_a_subset_of_options_with_another_default():
    assert parse(names=("channel_set",), defaults={"channel_set": "paper16"}) == AveragingParameters(
        channel_set="paper16"
    )
    parser = argparse.ArgumentParser()
    add_parameter_options(parser, names=("methods",))
    assert [a.dest for a in parser._actions if a.dest != "help"] == ["methods", "methods"]  # the option and --method
    assert parameter_field("reference").to_user(0) == 1
