//! Property: thousands of random mutations of the resolved nominal scenario
//! (numbers changed, arrays lengthened or shortened, types changed, keys
//! deleted) each either validate or are refused with a one-line error, and
//! never panic; every validated one runs 50 physics steps without a panic
//! (a run-time error is fine).

use dynimp::math::SplitMix64;
use dynimp::sim;
use toml::Value;

/// Mutations tried (a few thousand; about 10 s in release).
const MUTATIONS: usize = 2000;
/// Physics steps each validated mutation runs.
const STEPS: usize = 50;
/// The seed of the mutations (fixed: the test is reproducible).
const SEED: u64 = 0x5eed_0011;

/// Every leaf's path (table keys and array indices).
fn leaves(v: &Value, path: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
    match v {
        Value::Table(t) => {
            for (k, x) in t {
                path.push(k.clone());
                leaves(x, path, out);
                path.pop();
            }
        }
        Value::Array(a) => {
            out.push(path.clone());
            for (i, x) in a.iter().enumerate() {
                path.push(format!("#{i}"));
                leaves(x, path, out);
                path.pop();
            }
        }
        _ => out.push(path.clone()),
    }
}

fn at<'a>(v: &'a mut Value, path: &[String]) -> &'a mut Value {
    path.iter().fold(v, |v, k| match k.strip_prefix('#') {
        Some(i) => &mut v.as_array_mut().unwrap()[i.parse::<usize>().unwrap()],
        None => v.as_table_mut().unwrap().get_mut(k).unwrap(),
    })
}

fn pick<T: Clone>(rng: &mut SplitMix64, items: &[T]) -> T {
    items[(rng.next_u64() % items.len() as u64) as usize].clone()
}

fn mutate(rng: &mut SplitMix64, v: &mut Value) {
    let mut all = Vec::new();
    leaves(v, &mut Vec::new(), &mut all);
    let path = pick(rng, &all);
    let target = at(v, &path);
    match rng.next_u64() % 6 {
        // A number scaled, negated, zeroed or made extreme.
        0 | 1 => {
            let x = target.as_float().or(target.as_integer().map(|i| i as f64));
            let factor = pick(rng, &[0.0, -1.0, 1e-9, 1e9, 2.0, 0.5, 1e300, -1e-300]);
            let new = x.unwrap_or(1.0) * factor;
            *target = if target.is_integer() && new.abs() < 9e18 {
                Value::Integer(new as i64)
            } else {
                Value::Float(new)
            };
        }
        // A random value of another type.
        2 => {
            *target = pick(
                rng,
                &[
                    Value::String("x".into()),
                    Value::Boolean(true),
                    Value::Integer(i64::MAX),
                    Value::Float(f64::NAN),
                    Value::Float(f64::INFINITY),
                    Value::Array(vec![]),
                    Value::Table(Default::default()),
                ],
            );
        }
        // An array one longer or shorter.
        3 => {
            if let Value::Array(a) = target {
                if rng.next_u64().is_multiple_of(2) || a.is_empty() {
                    let x = a.first().cloned().unwrap_or(Value::Float(1.0));
                    a.push(x);
                } else {
                    a.pop();
                }
            } else {
                *target = Value::Array(vec![target.clone(), target.clone()]);
            }
        }
        // A uniform random number in a wide range.
        4 => *target = Value::Float(rng.range(-10.0, 10.0)),
        // A key deleted.
        _ => {
            if let Some((last, parent)) = path.split_last()
                && !last.starts_with('#')
            {
                at(v, parent).as_table_mut().unwrap().remove(last);
            }
        }
    }
}

#[test]
fn every_mutation_validates_or_is_refused_in_one_line() {
    let nominal = dynimp::scenario::load_builtin("wipe_dynamic").unwrap();
    let base: Value = toml::from_str(&nominal.resolved_toml()).unwrap();
    let mut rng = SplitMix64::new(SEED);
    let (mut valid, mut refused) = (0, 0);
    for n in 0..MUTATIONS {
        let mut v = base.clone();
        for _ in 0..=(rng.next_u64() % 3) {
            mutate(&mut rng, &mut v);
        }
        let text = toml::to_string(&v).unwrap();
        match dynimp::scenario::Scenario::from_text(&text, "mutant".into(), &nominal.origin) {
            Err(e) => {
                let line = e.to_string();
                assert!(
                    !line.contains('\n') && !line.is_empty(),
                    "mutation {n}: not one line: {line}\n{text}"
                );
                refused += 1;
            }
            Ok(scenario) => {
                valid += 1;
                if let Ok(mut s) = sim::build(&scenario) {
                    for _ in 0..STEPS {
                        if s.step(&mut []).is_err() {
                            break;
                        }
                    }
                }
            }
        }
    }
    assert!(valid > 0 && refused > 0, "valid {valid}, refused {refused}");
    eprintln!("{MUTATIONS} mutations: {valid} validated and ran {STEPS} steps, {refused} refused");
}
