//! Typed ids and the identity of a linkage (issue 14, item 6): a configuration made by
//! one linkage and passed to another's solve is an error naming both.

use linkdyn::{reference, Assembly, BodyId, Configuration, Error, Linkage};

#[test]
fn a_configuration_of_another_linkage_is_refused_naming_both() {
    let (a, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.5).unwrap();
    let (b, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.5).unwrap();
    assert_ne!(a.identity(), b.identity());
    let mut cfg = a.solve_new(0.6).unwrap();
    assert_eq!(cfg.owner(), Some(a.identity()));
    let before = cfg.clone();
    let e = b.solve(0.7, &mut cfg).unwrap_err();
    let Error::OtherLinkage { owner, linkage, .. } = &e else {
        panic!("{e}")
    };
    assert_eq!((*owner, *linkage), (a.identity(), b.identity()));
    let text = e.to_string();
    assert!(
        text.contains(&a.identity().to_string()) && text.contains(&b.identity().to_string()),
        "{text}"
    );
    // Refused before anything is written, unsolved configurations of `a` alike.
    assert_eq!(cfg, before);
    assert!(matches!(
        b.solve(0.7, &mut a.configuration()),
        Err(Error::OtherLinkage { .. })
    ));
    // The legitimate ways: b's own configuration, or a clone of a (the same mechanism).
    let own = b.solve_new(0.7).unwrap();
    assert!((own.body(BodyId(3)).angle - a.solve_new(0.7).unwrap().body(3).angle).abs() < 1e-12);
    let twin = a.clone();
    assert_eq!(twin.identity(), a.identity());
    twin.solve(0.7, &mut cfg).unwrap();
    // A configuration of nobody's is taken by the first linkage that solves it.
    let mut free = Configuration::new(a.body_count(), a.coordinate_count());
    assert_eq!(free.owner(), None);
    b.solve(0.7, &mut free).unwrap();
    assert_eq!(free.owner(), Some(b.identity()));
    assert!(matches!(
        a.solve(0.7, &mut free),
        Err(Error::OtherLinkage { .. })
    ));
}
